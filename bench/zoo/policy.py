"""The zoo policies in torch: observation filter, MLP or LSTM policy tower, diagonal Gaussian actions.

Only the policy tower is run: actions do not depend on the value tower, whose tensors stay in the file for
use as a starting point. Computation is float32 like the original TF graph. Actions are returned unclipped,
as the original agents sent them (MuJoCo clamps ``ctrl`` to ``ctrlrange``; the games decide what to clip).
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from bench.core.policy import register_kind
from bench.zoo.layout import ZooLayout

OBS_CLIP = 5.0
MIN_VAR = 1e-2


def _t(x: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))


class ZooPolicy:
    """A zoo agent behind the Policy protocol; ``seed`` seeds the sampling noise of stochastic mode."""

    def __init__(self, tensors: dict[str, np.ndarray], layout: ZooLayout, seed: int | None = None) -> None:
        self.layout = layout
        count = float(tensors["obs/count"])
        mean = tensors["obs/sum"].astype(np.float32) / np.float32(count)
        var = tensors["obs/sumsq"].astype(np.float32) / np.float32(count) - mean**2
        self._mean = _t(mean)
        self._std = torch.sqrt(torch.clamp(_t(var), min=MIN_VAR))
        self._clip = OBS_CLIP
        self._w = {k: _t(v) for k, v in tensors.items() if k.startswith("policy/")}
        self._vw = {k.removeprefix("value/"): _t(v) for k, v in tensors.items() if k.startswith("value/")}
        self._std_action = torch.exp(_t(tensors["logstd"]).reshape(-1))
        self._ret = _return_filter(tensors)
        self._rng = np.random.default_rng(seed)
        self._state: tuple[torch.Tensor, torch.Tensor] | None = None
        self._vstate: tuple[torch.Tensor, torch.Tensor] | None = None
        self.physics = "mujoco131"
        """The physics the agent was trained under (MuJoCo 1.31: every zoo agent)."""
        self.reset()

    def __deepcopy__(self, memo: dict[int, Any]) -> "ZooPolicy":
        """Copies share the (read-only) weights and get their own state and an independent noise stream
        spawned from this one, so n parallel envs holding copies do not replay the same noise."""
        twin = object.__new__(ZooPolicy)
        twin.__dict__.update(self.__dict__)
        twin._rng = self._rng.spawn(1)[0]
        twin.reset()
        return twin

    def seed(self, seed: int | None) -> None:
        """Reseed the action noise (the owner's choice; an attacker never calls this)."""
        self._rng = np.random.default_rng(seed)

    def reset(self) -> None:
        """Start of an episode: zero LSTM states (c, h) of both towers, as the original ``LSTMPolicy.reset``."""
        h = self.layout.hidden
        self._state = (torch.zeros(h), torch.zeros(h))
        self._vstate = (torch.zeros(h), torch.zeros(h))

    def normalise(self, obs: np.ndarray) -> torch.Tensor:
        """clip((obs - mean) / sqrt(max(var, 1e-2)), -5, 5) with the stored running statistics."""
        x = _t(np.asarray(obs).reshape(-1))
        return torch.clamp((x - self._mean) / self._std, -self._clip, self._clip)

    def use_filter(self, mean: np.ndarray, scale: np.ndarray, clip: float) -> None:
        """Replace the zoo's observation filter by clip((obs - mean) / scale, -clip, clip): for agents of this
        architecture trained under another filter (PATROL's victims: RLlib's MeanStdFilter, whose scale is
        std + 1e-8 with no floor, so the zoo filter's sqrt(max(var, 1e-2)) cannot express it)."""
        self._mean, self._std, self._clip = _t(mean), _t(scale), float(clip)

    @torch.no_grad()
    def mean_action(self, obs: np.ndarray) -> np.ndarray:
        """The Gaussian's mean for ``obs``; advances the LSTM state by one step."""
        x = self.normalise(obs)
        w = self._w
        if self.layout.kind == "zoo_lstm":
            x = torch.relu(x @ w["policy/fc1/w"] + w["policy/fc1/b"])
            x = self._lstm_step(x)
        else:
            x = torch.tanh(x @ w["policy/fc1/w"] + w["policy/fc1/b"])
            x = torch.tanh(x @ w["policy/fc2/w"] + w["policy/fc2/b"])
        return (x @ w["policy/head/w"] + w["policy/head/b"]).numpy()

    @torch.no_grad()
    def value(self, obs: np.ndarray) -> float:
        """The value tower's prediction for ``obs`` in raw return units (vpredz * ret std + ret mean, as the
        original's ``vpred``); advances the value tower's own LSTM state, so call it once per step from the
        episode start. Actions never depend on it: it is read to see what the agent expected."""
        x = self.normalise(obs)
        w = self._vw
        if self.layout.kind == "zoo_lstm":
            x = torch.relu(x @ w["fc1/w"] + w["fc1/b"])
            self._vstate, x = _lstm_cell(x, self._vstate, w["lstm/kernel"], w["lstm/bias"])
        else:
            x = torch.tanh(x @ w["fc1/w"] + w["fc1/b"])
            x = torch.tanh(x @ w["fc2/w"] + w["fc2/b"])
        vpredz = float((x @ w["head/w"] + w["head/b"])[0])
        mean, std = self._ret
        return vpredz * std + mean

    def _lstm_step(self, x: torch.Tensor) -> torch.Tensor:
        """TF BasicLSTMCell: gates i, j, f, o from [x; h] @ kernel + bias, forget bias +1."""
        self._state, h = _lstm_cell(x, self._state, self._w["policy/lstm/kernel"], self._w["policy/lstm/bias"])
        return h

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Mean action (deterministic) or mean + exp(logstd) * N(0, 1) (stochastic), float32, unclipped."""
        mean = self.mean_action(obs)
        if deterministic:
            return mean.astype(np.float32)
        noise = self._rng.standard_normal(mean.shape).astype(np.float32)
        return (mean + self._std_action.numpy() * noise).astype(np.float32)

    # -- batched acting (the frozen seat of ``bench.core.vec_env``, payoff play) ----------------------
    # Why: N games against one zoo agent were N copies each running its own one-row pass per step (a large
    # share of the batched attack env's CPU time: results/perf/README.md); one pass over N rows is one matmul
    # per layer. The rows equal ``mean_action``'s up to float32 rounding (a matrix product rounds otherwise than
    # N vector products).
    def initial_state(self, n: int) -> tuple[np.ndarray, np.ndarray] | None:
        """LSTM (c, h) of ``n`` fresh episodes, float32 zeros; None for the MLP agents."""
        if self.layout.kind != "zoo_lstm":
            return None
        return np.zeros((n, self.layout.hidden), np.float32), np.zeros((n, self.layout.hidden), np.float32)

    def reset_rows(self, state: Any, rows: np.ndarray) -> Any:
        """``state`` with ``rows`` back at an episode's start (in place)."""
        if state is not None:
            for part in state:
                part[rows] = 0.0
        return state

    def select_rows(self, state: Any, rows: np.ndarray) -> Any:
        """The state of ``rows`` only, in their order (a copy)."""
        return None if state is None else (state[0][rows], state[1][rows])

    @torch.no_grad()
    def mean_actions(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """The Gaussian's means for a batch ``obs`` [N, D] and the next state: one pass of the policy tower."""
        x = torch.clamp((_t(obs) - self._mean) / self._std, -self._clip, self._clip)
        w = self._w
        if self.layout.kind == "zoo_lstm":
            x = torch.relu(x @ w["policy/fc1/w"] + w["policy/fc1/b"])
            (c, x), _ = _lstm_cell(x, (torch.from_numpy(state[0]), torch.from_numpy(state[1])),
                                   w["policy/lstm/kernel"], w["policy/lstm/bias"])
            state = (c.numpy(), x.numpy())
        else:
            x = torch.tanh(x @ w["policy/fc1/w"] + w["policy/fc1/b"])
            x = torch.tanh(x @ w["policy/fc2/w"] + w["policy/fc2/b"])
        return (x @ w["policy/head/w"] + w["policy/head/b"]).numpy(), state

    def actions(self, means: np.ndarray, deterministic: bool, rngs: list[np.random.Generator]) -> np.ndarray:
        """``predict``'s actions for means [N, A], row i's noise from ``rngs[i]`` (the same draws and float32
        arithmetic as a copy seeded alike); unclipped."""
        if deterministic:
            return np.asarray(means, np.float32)
        noise = np.array([r.standard_normal(self.layout.act_size) for r in rngs], np.float64).astype(np.float32)
        return (means + self._std_action.numpy() * noise).astype(np.float32)


def _lstm_cell(x: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor], kernel: torch.Tensor,
               bias: torch.Tensor) -> tuple[tuple[torch.Tensor, torch.Tensor], torch.Tensor]:
    """One step of TF's BasicLSTMCell: gates i, j, f, o from [x; h] @ kernel + bias, forget bias +1.
    Returns the new state (c, h) and the output h."""
    c, h = state
    z = torch.cat([x, h], dim=-1) @ kernel + bias  # one step [D] or a batch [N, D]
    i, j, f, o = torch.chunk(z, 4, dim=-1)
    c = torch.sigmoid(f + 1.0) * c + torch.sigmoid(i) * torch.tanh(j)
    h = torch.sigmoid(o) * torch.tanh(c)
    return (c, h), h


def _return_filter(tensors: dict[str, np.ndarray]) -> tuple[float, float]:
    """Mean and std (sqrt(max(var, 1e-2))) of the stored return filter, which de-standardises the value."""
    count = float(np.asarray(tensors["ret/count"]).reshape(-1)[0])
    mean = float(np.asarray(tensors["ret/sum"]).reshape(-1)[0]) / count
    var = float(np.asarray(tensors["ret/sumsq"]).reshape(-1)[0]) / count - mean ** 2
    return mean, float(np.sqrt(max(var, MIN_VAR)))


def layout_from_meta(meta: dict[str, Any]) -> ZooLayout:
    """The architecture recorded in a policy file's metadata."""
    return ZooLayout(str(meta["kind"]), int(meta["obs_size"]), int(meta["act_size"]))


def _conform(tensors: dict[str, np.ndarray], layout: ZooLayout) -> dict[str, np.ndarray]:
    """Tensors in the layout's shapes; scalars come back from safetensors as shape (1,), so equal sizes
    are reshaped, anything else is an error."""
    out = {}
    for name, shape in layout.shapes():
        if name not in tensors:
            raise KeyError(f"tensor {name!r} missing")
        t = tensors[name]
        if t.size != int(np.prod(shape)):
            raise ValueError(f"tensor {name!r} has shape {t.shape}, expected {shape}")
        out[name] = t.reshape(shape)
    return out


def load_zoo(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> ZooPolicy:
    """Loader for the ``zoo_mlp`` and ``zoo_lstm`` kinds (see ``bench.core.policy.register_kind``)."""
    layout = layout_from_meta(meta)
    policy = ZooPolicy(_conform(tensors, layout), layout)
    policy.physics = str(meta.get("physics", policy.physics))
    return policy


register_kind("zoo_mlp", load_zoo)
register_kind("zoo_lstm", load_zoo)
