"""Loaders of the SB3 policy kinds (``sb3_mlp``, ``sb3_lstm``): safetensors weights + JSON metadata.

A file holds the module's state dict (the normaliser's buffers included, so it is self-contained) and, for
policies trained with a running normaliser, its statistics under ``obs_rms/`` (what further training continues).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.policy import register_kind
from bench.core.sb3.lstm_policy import SB3LSTMPolicy
from bench.core.sb3.normalize import split_tensors
from bench.core.sb3.policy import ACTIVATION, SB3Policy, TorchPolicy


def physics_of(meta: dict[str, Any]) -> str:
    """The physics a policy file was trained under: its ``physics`` entry; files written before the entry
    existed were trained under the then default, current MuJoCo's masses."""
    return str(meta.get("physics") or "mujoco4")


def _box(meta: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    act_size = int(meta["act_size"])
    low, high = np.asarray(meta["act_low"], np.float32), np.asarray(meta["act_high"], np.float32)
    if low.shape != (act_size,) or high.shape != (act_size,):
        raise ValueError("act_low / act_high must have act_size entries")
    return low, high


def _checked(policy: TorchPolicy) -> TorchPolicy:
    try:
        policy.module()
    except RuntimeError as err:  # load_state_dict: missing, unexpected or mis-shaped tensors
        raise ValueError(str(err).splitlines()[0]) from None
    return policy


def load_sb3(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> SB3Policy:
    """Loader of kind ``sb3_mlp``; meta: sizes, action box, net_arch, activation."""
    if meta.get("activation", ACTIVATION) != ACTIVATION:
        raise ValueError(f"only {ACTIVATION} activation is supported, got {meta.get('activation')!r}")
    low, high = _box(meta)
    weights, stats = split_tensors(tensors)
    policy = SB3Policy({k: np.asarray(v, np.float32) for k, v in weights.items()}, int(meta["obs_size"]), low, high,
                       tuple(meta["net_arch"]), int(meta.get("seed", 0)), str(meta.get("origin", "random")),
                       physics_of(meta), stats)
    return _checked(policy)  # type: ignore[return-value]


def load_sb3_lstm(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> SB3LSTMPolicy:
    """Loader of kind ``sb3_lstm``; meta: sizes and action box (the structure is fixed)."""
    if int(meta.get("lstm_hidden", SB3LSTMPolicy.hidden)) != SB3LSTMPolicy.hidden:
        raise ValueError(f"only LSTM width {SB3LSTMPolicy.hidden} is supported, got {meta.get('lstm_hidden')}")
    low, high = _box(meta)
    weights, stats = split_tensors(tensors)
    policy = SB3LSTMPolicy({k: np.asarray(v, np.float32) for k, v in weights.items()}, int(meta["obs_size"]), low,
                           high, int(meta.get("seed", 0)), str(meta.get("origin", "random")), physics_of(meta), stats)
    return _checked(policy)  # type: ignore[return-value]


register_kind("sb3_mlp", load_sb3)
register_kind("sb3_lstm", load_sb3_lstm)
