"""The ``rllib_filtered`` policy kind: a zoo-architecture network (MLP or LSTM) behind RLlib's observation
filter, as PATROL's victims were trained and evaluated: clip((obs - mean) / (std + 1e-8), -clip, clip), then
the network with no normalisation of its own.

The file holds the zoo layout's tower tensors (``bench.literature.convert``) and the filter as
``filter/mean``, ``filter/scale``, ``filter/clip``; the architecture is ``meta["arch"]``. The network is the
zoo's (``bench.zoo.policy.ZooPolicy``, so batched acting, value and reseeding are the zoo's too); it is built
with a neutral zoo filter that ``use_filter`` then replaces, and a neutral return filter, since PATROL's value
head predicts raw returns.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.policy import register_kind
from bench.zoo.policy import ZooPolicy, load_zoo

KIND = "rllib_filtered"
FILTER = ("filter/mean", "filter/scale", "filter/clip")


def neutral_filters(obs_size: int) -> dict[str, np.ndarray]:
    """Zoo filter entries that the zoo code accepts and ``use_filter`` overrides (mean 0, var 1, count 1)."""
    one = np.ones((), np.float32)
    return {"ret/sum": np.zeros((), np.float32), "ret/sumsq": one, "ret/count": one,
            "obs/sum": np.zeros(obs_size, np.float32), "obs/sumsq": np.ones(obs_size, np.float32), "obs/count": one}


def load_rllib_filtered(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> ZooPolicy:
    """Loader of the ``rllib_filtered`` kind (``bench.core.policy.register_kind``)."""
    for name in FILTER:
        if name not in tensors:
            raise KeyError(f"tensor {name!r} missing")
    towers = {k: v for k, v in tensors.items() if not k.startswith("filter/")}
    policy = load_zoo({**neutral_filters(int(meta["obs_size"])), **towers}, {**meta, "kind": meta["arch"]})
    mean, scale = tensors["filter/mean"].reshape(-1), tensors["filter/scale"].reshape(-1)
    if mean.size != int(meta["obs_size"]) or scale.size != mean.size:
        raise ValueError(f"filter of size {mean.size}/{scale.size}, metadata says obs {meta['obs_size']}")
    policy.use_filter(mean, scale, float(tensors["filter/clip"].reshape(-1)[0]))
    return policy


register_kind(KIND, load_rllib_filtered)
