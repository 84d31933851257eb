"""Zoo agents as starting points of the SB3 learners (``learner.init=zoo:v<N>``).

The learners live below the zoo (``bench.core`` never imports ``bench.zoo``): ``bench.core.game_learner`` looks
this class up by its registered entry point and hands an instance to the learner, which calls it with a
freshly initialised template policy of the seat and gets the zoo agent's weights in that policy's layout.

Mapping (``bench.zoo.layout`` names): the observation filter becomes the fixed in-policy normaliser,
clip((obs - mean) / sqrt(max(var, 1e-2)), -5, 5) computed in float32 exactly as ``ZooPolicy``; TF kernels
[in, out] become torch weights [out, in]; TF's BasicLSTMCell (kernel over [x; h], gates i, j, f, o, forget bias
+1) becomes torch's LSTM (weight_ih, weight_hh, gates i, f, g, o; the +1 folded into bias_ih, bias_hh = 0);
logstd becomes log_std. The value heads are kept as stored, standardised by the zoo's return filter (the units
that reward normalisation trains them in). Every pool member of a seat starts from the same version.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from bench.core.errors import BenchError
from bench.zoo.catalog import entry_for
from bench.zoo.files import zoo_tensors
from bench.zoo.resolve import require_zoo_file

MIN_VAR = 1e-2
OBS_CLIP = 5.0
ARCH_OF_KIND = {"zoo_mlp": "mlp", "zoo_lstm": "lstm"}


class ZooStart:
    """The zoo agent of version ``version`` for each seat of ``game``; picklable (paths only, tensors cached)."""

    def __init__(self, game: str, spec: str) -> None:
        source, _, version = spec.partition(":v")
        if source != "zoo" or not version.isdigit():
            raise BenchError(f"learner.init must be none or 'zoo:v<N>', got {spec!r}")
        self.game, self.spec, self.version = game, spec, int(version)
        entries = [entry_for(game, seat) for seat in (0, 1)]
        kinds = {e.kind for e in entries}
        self.arch = ARCH_OF_KIND[kinds.pop()] if len(kinds) == 1 else "mixed"
        """``mlp`` or ``lstm``: the architecture of this game's zoo agents."""
        self.paths: tuple[Path, Path] = tuple(self._path(e, seat) for seat, e in enumerate(entries))  # type: ignore
        self._cache: dict[int, dict[str, np.ndarray]] = {}
        self._sources: dict[int, str] = {}
        """The original file name of each seat's agent (``meta['source']``, the same for a shipped file)."""

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("_cache", "_sources")}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._cache, self._sources = {}, {}

    def _path(self, entry: Any, seat: int) -> Path:
        if self.version not in entry.versions:
            raise BenchError(f"learner.init={self.spec}: {self.game} has zoo versions "
                             f"{', '.join(f'v{v}' for v in entry.versions)} for seat {seat}")
        return require_zoo_file(entry, self.version, f"learner.init={self.spec}: ")

    def check(self, arch: str, net_arch: tuple[int, ...]) -> None:
        """Refuse a learner architecture that cannot hold these zoo agents (one BenchError line)."""
        if arch != self.arch:
            raise BenchError(f"learner.init={self.spec}: the {self.game} zoo agents are {self.arch.upper()}s, which "
                             f"a learner.arch={arch} policy cannot represent; use learner.arch={self.arch} (or auto) "
                             "or learner.init=none")
        if arch == "mlp" and tuple(net_arch) != (64, 64):
            raise BenchError(f"learner.init={self.spec} needs learner.net_arch=[64, 64] (the zoo MLPs)")

    def __call__(self, player: int, template: Any) -> Any:
        """``template`` (a fresh policy of seat ``player``) carrying the seat's zoo agent; fixed normaliser."""
        if player not in self._cache:
            tensors, meta = zoo_tensors(self.paths[player])
            mapper = zoo_lstm_weights if self.arch == "lstm" else zoo_mlp_weights
            self._cache[player] = mapper(tensors, template.weights)
            self._sources[player] = str(meta["source"])
        policy = template.with_weights(dict(self._cache[player]))
        policy.obs_rms = None
        policy.origin = f"{self.spec} ({self._sources[player]})"
        return policy


def _filter(tensors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The zoo observation filter as normaliser buffers, in float32 as ``ZooPolicy`` computes it."""
    count = np.float32(np.asarray(tensors["obs/count"]).reshape(-1)[0])
    mean = tensors["obs/sum"].astype(np.float32) / count
    var = tensors["obs/sumsq"].astype(np.float32) / count - mean**2
    std = np.sqrt(np.maximum(var, np.float32(MIN_VAR))).astype(np.float32)
    return {"mean": mean, "std": std, "clip": np.array([OBS_CLIP], np.float32)}


def _fill(template: dict[str, np.ndarray], mapped: dict[str, np.ndarray], norm: dict[str, np.ndarray]
          ) -> dict[str, np.ndarray]:
    """Every template entry from ``mapped`` (normaliser buffers from ``norm``), shapes checked."""
    out = {}
    for name, ref in template.items():
        head, _, leaf = name.rpartition(".")
        value = norm[leaf] if head.endswith("features_extractor") and leaf in norm else mapped[name]
        value = np.ascontiguousarray(value, dtype=np.float32)
        if value.shape != ref.shape:
            raise BenchError(f"zoo tensor for {name} has shape {value.shape}, the SB3 policy needs {ref.shape}")
        out[name] = value
    return out


def zoo_mlp_weights(tensors: dict[str, np.ndarray], template: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The state dict of a 64-64 tanh SB3 MlpPolicy carrying a zoo MLP."""
    mapped: dict[str, np.ndarray] = {}
    for tower, prefix in (("policy", "mlp_extractor.policy_net"), ("value", "mlp_extractor.value_net")):
        for i, layer in enumerate(("fc1", "fc2")):
            mapped[f"{prefix}.{2 * i}.weight"] = tensors[f"{tower}/{layer}/w"].T
            mapped[f"{prefix}.{2 * i}.bias"] = tensors[f"{tower}/{layer}/b"]
    mapped.update(_heads(tensors))
    return _fill(template, mapped, _filter(tensors))


def tf_lstm_to_torch(kernel: np.ndarray, bias: np.ndarray, inputs: int) -> dict[str, np.ndarray]:
    """torch ``nn.LSTM`` tensors of a TF BasicLSTMCell: gates (i, j, f, o) -> (i, f, g=j, o); forget bias +1."""
    i, j, f, o = np.split(kernel, 4, axis=1)
    bi, bj, bf, bo = np.split(bias, 4)
    stacked = np.concatenate([i, f, j, o], axis=1)  # [inputs + hidden, 4 hidden]
    return {"weight_ih_l0": stacked[:inputs].T, "weight_hh_l0": stacked[inputs:].T,
            "bias_ih_l0": np.concatenate([bi, bf + np.float32(1.0), bj, bo]),
            "bias_hh_l0": np.zeros_like(bias)}


def zoo_lstm_weights(tensors: dict[str, np.ndarray], template: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The state dict of the recurrent SB3 policy (``bench.core.sb3.lstm_policy``) carrying a zoo LSTM."""
    mapped: dict[str, np.ndarray] = {}
    for tower, side in (("policy", "pi"), ("value", "vf")):
        w = tensors[f"{tower}/fc1/w"]
        for prefix in (f"{side}_features_extractor", *(("features_extractor",) if side == "pi" else ())):
            mapped[f"{prefix}.fc.weight"] = w.T
            mapped[f"{prefix}.fc.bias"] = tensors[f"{tower}/fc1/b"]
        lstm = tf_lstm_to_torch(tensors[f"{tower}/lstm/kernel"], tensors[f"{tower}/lstm/bias"], w.shape[1])
        name = "lstm_actor" if side == "pi" else "lstm_critic"
        mapped.update({f"{name}.{k}": v for k, v in lstm.items()})
    mapped.update(_heads(tensors))
    return _fill(template, mapped, _filter(tensors))


def _heads(tensors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {"action_net.weight": tensors["policy/head/w"].T, "action_net.bias": tensors["policy/head/b"],
            "value_net.weight": tensors["value/head/w"].T, "value_net.bias": tensors["value/head/b"],
            "log_std": tensors["logstd"].reshape(-1)}
