"""Running observation normalisation for fresh policies, frozen into the policy when training ends.

During ``train`` the rollout envs are wrapped in SB3's ``VecNormalize`` (as Gleave et al.; PATROL's RLlib
``MeanStdFilter`` is the same running mean/std), started from the policy's own statistics, while the policy's
in-module normaliser is set to the identity (the wrapper already normalises). When training ends the
statistics are folded back into the normaliser's buffers (mean, std = sqrt(var + eps), clip), so the policy's
weights alone map raw observations to actions and a saved file plays the same anywhere; the statistics
themselves (mean, var, count) travel beside the weights so the next ``train`` call continues them.

Zoo-initialised policies carry no statistics (``None``): their zoo filter stays fixed inside the policy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

CLIP = 10.0
"""VecNormalize's default observation clip."""
EPS = 1e-8
"""VecNormalize's default epsilon."""
PREFIX = "obs_rms/"
"""Tensor-name prefix of the statistics in policy files."""


@dataclass(frozen=True)
class ObsStats:
    """Running mean, variance and sample count of one seat's observations (float64, as VecNormalize)."""

    mean: np.ndarray
    var: np.ndarray
    count: float

    @staticmethod
    def fresh(dim: int) -> "ObsStats":
        """VecNormalize's starting point: mean 0, var 1, count 1e-4."""
        return ObsStats(np.zeros(dim), np.ones(dim), 1e-4)

    def tensors(self) -> dict[str, np.ndarray]:
        return {f"{PREFIX}mean": self.mean.astype(np.float64), f"{PREFIX}var": self.var.astype(np.float64),
                f"{PREFIX}count": np.array([self.count], np.float64)}

    @staticmethod
    def from_tensors(tensors: dict[str, np.ndarray]) -> "ObsStats | None":
        if f"{PREFIX}mean" not in tensors:
            return None
        return ObsStats(np.asarray(tensors[f"{PREFIX}mean"], np.float64), np.asarray(tensors[f"{PREFIX}var"],
                        np.float64), float(np.asarray(tensors[f"{PREFIX}count"]).reshape(-1)[0]))


def split_tensors(tensors: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], ObsStats | None]:
    """A policy file's tensors as (module weights, running statistics or None)."""
    weights = {k: v for k, v in tensors.items() if not k.startswith(PREFIX)}
    return weights, ObsStats.from_tensors(tensors)


def _normaliser_keys(weights: dict[str, np.ndarray]) -> dict[str, list[str]]:
    """State-dict keys of every normaliser buffer (one per features extractor, aliases included)."""
    out: dict[str, list[str]] = {"mean": [], "std": [], "clip": []}
    for key in weights:
        head, _, leaf = key.rpartition(".")
        if head.endswith("features_extractor") and leaf in out:
            out[leaf].append(key)
    return out


def with_normaliser(weights: dict[str, np.ndarray], mean: np.ndarray, std: np.ndarray, clip: float
                    ) -> dict[str, np.ndarray]:
    """``weights`` with every normaliser buffer set to (mean, std, clip)."""
    out = dict(weights)
    values = {"mean": np.asarray(mean, np.float32), "std": np.asarray(std, np.float32),
              "clip": np.array([clip], np.float32)}
    for leaf, keys in _normaliser_keys(weights).items():
        for key in keys:
            out[key] = values[leaf].reshape(weights[key].shape).copy()
    return out


def frozen(weights: dict[str, np.ndarray], stats: ObsStats) -> dict[str, np.ndarray]:
    """``weights`` whose normaliser applies ``stats`` exactly as VecNormalize does."""
    return with_normaliser(weights, stats.mean, np.sqrt(stats.var + EPS), CLIP)


def identity(weights: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``weights`` whose normaliser passes observations through (training under VecNormalize)."""
    dim = next(iter(_normaliser_keys(weights)["mean"]))
    size = weights[dim].size
    return with_normaliser(weights, np.zeros(size), np.ones(size), float("inf"))


def wrap(venv: Any, stats: ObsStats | None, norm_reward: bool, gamma: float) -> Any:
    """``venv`` under VecNormalize: observations from ``stats`` on (none if None), rewards if asked."""
    if stats is None and not norm_reward:
        return venv
    from stable_baselines3.common.vec_env import VecNormalize

    wrapped = VecNormalize(venv, norm_obs=stats is not None, norm_reward=norm_reward, clip_obs=CLIP, gamma=gamma,
                           epsilon=EPS)
    if stats is not None:
        wrapped.obs_rms.mean = stats.mean.copy()
        wrapped.obs_rms.var = stats.var.copy()
        wrapped.obs_rms.count = float(stats.count)
    return wrapped


def read(venv: Any) -> ObsStats:
    """The observation statistics a VecNormalize has reached."""
    rms = venv.obs_rms
    return ObsStats(np.asarray(rms.mean, np.float64).copy(), np.asarray(rms.var, np.float64).copy(), float(rms.count))
