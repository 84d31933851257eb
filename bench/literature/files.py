"""Reading the literature victims' original files with the project's restricted unpickler.

PATROL's ``model`` is a pickled ``collections.OrderedDict`` of TF variable name -> float32 array; its
``obs_rms`` an RLlib ``MeanStdFilter`` holding a ``RunningStat`` (``_n``, ``_M`` mean, ``_S`` sum of squared
deviations). A retrained victim's ``.pkl`` is a stable-baselines ``PPO2`` save like the adversaries'. So
``LitUnpickler`` is the adversaries' ``SB2Unpickler`` plus exactly these names: ``OrderedDict`` (a plain
mapping, built for real) and the two RLlib filter classes (inert placeholders, as the SB2 library objects are).
Every other global is refused before it is imported, so a malicious pickle's payload never runs.
"""
from __future__ import annotations

import collections
from pathlib import Path
from typing import Any

import numpy as np

from bench.adversaries.files import Inert, SB2Unpickler
from bench.adversaries.files import safe_unpickle as adversary_unpickle
from bench.core.errors import BenchError
from bench.zoo.files import read_zoo_array

RLLIB_GLOBALS = frozenset({("ray.rllib.utils.filter", "MeanStdFilter"), ("ray.rllib.utils.filter", "RunningStat")})
"""The RLlib classes PATROL's ``obs_rms`` files name (found by listing them): each becomes ``Inert``."""
RLLIB_EPS = 1e-8
"""RLlib's ``MeanStdFilter``: (x - mean) / (std + 1e-8)."""


class LitUnpickler(SB2Unpickler):
    """SB2Unpickler's arrays and placeholders, plus ``OrderedDict`` and inert RLlib filters; nothing else."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) == ("collections", "OrderedDict"):
            return collections.OrderedDict
        if (module, name) in RLLIB_GLOBALS:
            return Inert
        return super().find_class(module, name)


def safe_unpickle(path: Path) -> Any:
    """The object tree of ``path``; a missing file or a refused global is one BenchError line."""
    if not Path(path).is_file():
        raise BenchError(f"literature victim file not found: {path}")
    return adversary_unpickle(Path(path), LitUnpickler)


def _float_array(x: Any, what: str) -> np.ndarray:
    if type(x) is not np.ndarray or x.dtype.kind != "f" or not np.all(np.isfinite(x)):
        raise BenchError(f"{what} is not a finite float array ({type(x).__name__})")
    return x


def read_patrol_model(path: Path) -> dict[str, np.ndarray]:
    """Variable name (scope prefix ``model_1/`` etc. stripped) -> array of a PATROL ``model`` file."""
    obj = safe_unpickle(path)
    if not isinstance(obj, dict) or not obj:
        raise BenchError(f"{path} is not a PATROL model (an OrderedDict of variable name -> array)")
    out = {}
    for key, value in obj.items():
        if not isinstance(key, str):
            raise BenchError(f"{path}: variable name {key!r} is not a string")
        out[key.split("/", 1)[1] if "/" in key else key] = _float_array(value, f"{path} {key}")
    return out


def read_rllib_filter(path: Path) -> dict[str, np.ndarray]:
    """``filter/mean``, ``filter/scale`` (std + 1e-8, std from ``_S / (_n - 1)``) and ``filter/clip`` of an
    RLlib ``MeanStdFilter`` pickle, as plain arrays."""
    obj = safe_unpickle(path)
    state = obj.state if isinstance(obj, Inert) and isinstance(getattr(obj, "state", None), dict) else {}
    rs = state.get("rs")
    stat = rs.state if isinstance(rs, Inert) and isinstance(getattr(rs, "state", None), dict) else {}
    if not {"_n", "_M", "_S"} <= set(stat) or not {"demean", "destd", "clip"} <= set(state):
        raise BenchError(f"{path} is not an RLlib MeanStdFilter (demean, destd, clip, rs._n/_M/_S)")
    n = float(stat["_n"])
    if not state["demean"] or not state["destd"] or n < 2:
        raise BenchError(f"{path}: only a demeaning, destandardising filter with >= 2 samples is supported")
    mean = _float_array(np.asarray(stat["_M"]), f"{path} _M").astype(np.float64)
    var = _float_array(np.asarray(stat["_S"]), f"{path} _S").astype(np.float64) / (n - 1)
    clip = float(state["clip"])
    if not clip > 0:
        raise BenchError(f"{path}: filter clip {clip} is not positive")
    return {"filter/mean": mean, "filter/scale": np.sqrt(var) + RLLIB_EPS, "filter/clip": np.asarray(clip)}


def read_retrained(path: Path) -> list[np.ndarray]:
    """The trained arrays of a retrained victim: a ``.npy`` as one flat vector (in a list), a PPO2 ``.pkl`` as
    its policy's variable list ``params[0]``."""
    if Path(path).suffix == ".npy":
        return [read_zoo_array(Path(path))]
    obj = safe_unpickle(path)
    params = obj[1] if isinstance(obj, tuple) and len(obj) == 2 and isinstance(obj[1], list) else None
    arrays = params[0] if params and isinstance(params[0], list) else None
    if not arrays:
        raise BenchError(f"{path} is not a PPO2 save whose params[0] lists the victim's variables")
    return [_float_array(a, f"{path} variable {i}") for i, a in enumerate(arrays)]
