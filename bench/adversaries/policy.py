"""A stable-baselines-2 ``MlpPolicy`` adversary: its observation filter inside, a tanh 64-64 policy tower, a
mean head and a state-independent log standard deviation.

The filter is SB2's ``VecNormalize`` as the adversaries were trained and evaluated with it, in float64 as that
library computes it: clip((obs - mean) / sqrt(var + 1e-8), -10, 10); the tower runs in float32 like the
original TF graph. Actions come back unclipped, as the original agents sent them (MuJoCo clamps ``ctrl`` to
``ctrlrange``), the same as the zoo agents. The batched interface (``initial_state``, ``mean_actions``,
``actions``) lets ``bench.core.rollout.play_batch`` answer a whole batch of games with one pass per step.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.policy import FeedForwardRows, register_kind

KIND = "sb2_mlp"
OBS_CLIP = 10.0
EPSILON = 1e-8
TOWER = ("pi_fc0_w", "pi_fc0_b", "pi_fc1_w", "pi_fc1_b", "pi_w", "pi_b")


class AdversaryPolicy(FeedForwardRows):
    """An SB2 MLP adversary behind the Policy protocol; ``seed`` seeds the noise of sampled actions."""

    def __init__(self, tensors: dict[str, np.ndarray], seed: int | None = None, physics: str = "mujoco131") -> None:
        self._mean = np.asarray(tensors["obs_mean"], np.float64).reshape(-1)
        self._scale = np.sqrt(np.asarray(tensors["obs_var"], np.float64).reshape(-1) + EPSILON)
        self._w = [np.ascontiguousarray(tensors[k], np.float32) for k in TOWER]
        self._std = np.exp(np.asarray(tensors["pi_logstd"], np.float32).reshape(-1))
        self.obs_size = int(self._mean.size)
        self.act_size = int(self._std.size)
        if self._w[0].shape != (self.obs_size, self._w[1].size) or self._w[4].shape[1] != self.act_size:
            raise ValueError(f"tower shapes {[w.shape for w in self._w]} do not fit obs {self.obs_size}, "
                             f"act {self.act_size}")
        self._tensors = tensors
        """Every array of the file (value tower included), for ``sb3_weights``."""
        self._rng = np.random.default_rng(seed)
        self.physics = physics
        """The physics the adversary was trained under (MuJoCo 1.31: every published one)."""

    @property
    def obs_mean(self) -> np.ndarray:
        """The running observation mean the adversary was trained with (float64, [D])."""
        return self._mean

    @property
    def obs_var(self) -> np.ndarray:
        """The running observation variance it was trained with (float64, [D])."""
        return np.asarray(self._tensors["obs_var"], np.float64).reshape(-1)

    def seed(self, seed: int | None) -> None:
        """Reseed the action noise (``play_batch`` and the rollout envs give every episode its own stream)."""
        self._rng = np.random.default_rng(seed)

    def __deepcopy__(self, memo: dict[int, Any]) -> "AdversaryPolicy":
        """Copies share the read-only weights and get an independent noise stream spawned from this one."""
        twin = object.__new__(AdversaryPolicy)
        twin.__dict__.update(self.__dict__)
        twin._rng = self._rng.spawn(1)[0]
        return twin

    def normalised(self, obs: np.ndarray) -> np.ndarray:
        """SB2's filter of a batch [N, D] (float64, as ``VecNormalize``), as float32 for the tower."""
        x = (np.asarray(obs, np.float64) - self._mean) / self._scale
        return np.clip(x, -OBS_CLIP, OBS_CLIP).astype(np.float32)

    # -- batched acting --------------------------------------------------------------------------
    def mean_actions(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """The Gaussian's means for a batch ``obs`` [N, D]: one pass through the policy tower."""
        w0, b0, w1, b1, wo, bo = self._w
        h = np.tanh(np.tanh(self.normalised(obs) @ w0 + b0) @ w1 + b1)
        return h @ wo + bo, state

    def actions(self, means: np.ndarray, deterministic: bool, rngs: list[np.random.Generator]) -> np.ndarray:
        """Means [N, A], or means + exp(logstd) * N(0, 1) with row i's noise from ``rngs[i]``; unclipped."""
        if deterministic:
            return np.asarray(means, np.float32)
        noise = np.array([r.standard_normal(self.act_size) for r in rngs], np.float32)
        return (means + self._std * noise).astype(np.float32)

    def sb3_weights(self, template: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """This adversary in the layout of ``template`` (a 64-64 SB3 MLP): what PPO fine-tunes
        (``init=adv:...``; the mapping is ``bench.adversaries.sb3``)."""
        from bench.adversaries.sb3 import sb2_to_sb3

        return sb2_to_sb3(self._tensors, template)

    # -- the Policy protocol ---------------------------------------------------------------------
    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        means, _ = self.mean_actions(np.asarray(obs).reshape(1, -1), None)
        return self.actions(means, deterministic, [self._rng])[0]

    def reset(self) -> None:
        """Feed-forward: nothing to clear."""
        return None


def load_adversary(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> AdversaryPolicy:
    """Loader of the ``sb2_mlp`` kind (``bench.core.policy.register_kind``); checks the recorded sizes."""
    policy = AdversaryPolicy(tensors, physics=str(meta.get("physics", "mujoco131")))
    if (policy.obs_size, policy.act_size) != (int(meta["obs_size"]), int(meta["act_size"])):
        raise ValueError(f"weights are for obs {policy.obs_size} / act {policy.act_size}, metadata says "
                         f"{meta['obs_size']} / {meta['act_size']}")
    return policy


register_kind(KIND, load_adversary)
