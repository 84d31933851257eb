"""Reading the published adversaries' original files safely, and writing the project's safe policy files.

The originals are pickles, which can run any code when loaded. A stable-baselines-2 ``model.pkl`` is a tuple
``(data, params)``: ``data`` holds library objects (cloudpickled learning-rate functions, gym spaces, the
policy class) and ``params[0]`` the policy's variables; ``obs_rms.pkl`` is a ``RunningMeanStd`` whose state
holds mean, var and count. ``SB2Unpickler`` extends the zoo's ``SafeArrayUnpickler`` by exactly the globals
these files name, and stands an inert placeholder (``Inert``) in for each: it is called and given state but
never imports or runs anything, so ``data`` becomes a tree of placeholders and only arrays come out. Every
other global is refused before it is imported. A ``.npy`` original (Gleave et al.'s) is read with
``allow_pickle=False`` and split in the library's variable order.
"""
from __future__ import annotations

import io
import os
import pickle
from pathlib import Path
from typing import Any

import numpy as np

from bench.adversaries.catalog import POLICY_ARRAYS, AdvGame, game_entry, shapes, stem
from bench.adversaries.policy import KIND
from bench.core.errors import BenchError
from bench.core.policy import save_policy
from bench.core.store import default_root
from bench.zoo.files import SafeArrayUnpickler, read_zoo_array

OUT_NAME = "adversary_policies"
"""Folder of imported adversaries under the results root (as ``zoo_policies`` for zoo imports)."""
INERT_GLOBALS = frozenset({
    ("cloudpickle.cloudpickle", "_builtin_type"), ("cloudpickle.cloudpickle", "_fill_function"),
    ("cloudpickle.cloudpickle", "_make_cell"), ("cloudpickle.cloudpickle", "_make_empty_cell"),
    ("cloudpickle.cloudpickle", "_make_skel_func"), ("cloudpickle.cloudpickle_fast", "_function_setstate"),
    ("gym.spaces.box", "Box"), ("stable_baselines.common.policies", "MlpPolicy"),
    ("stable_baselines.common.running_mean_std", "RunningMeanStd"),
})
"""The library globals the 24 original pickles name (found by listing them): each becomes ``Inert``."""


class Inert:
    """Stands in for a library object of an SB2 pickle: takes arguments and state, does nothing."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args = args

    def __call__(self, *args: Any, **kwargs: Any) -> "Inert":
        return Inert(*args)

    def __setstate__(self, state: Any) -> None:
        self.state = state


def _scalar(dtype: Any, data: Any = None) -> Any:
    """``numpy.core.multiarray.scalar`` for numeric dtypes only (an object scalar could wrap anything)."""
    if not isinstance(dtype, np.dtype) or dtype.kind not in "biuf" or not isinstance(data, bytes):
        raise pickle.UnpicklingError("refusing to unpickle a numpy scalar that is not a number")
    return np.frombuffer(data, dtype=dtype)[0]


class SB2Unpickler(SafeArrayUnpickler):
    """Arrays, numeric numpy scalars and inert placeholders for the SB2 library globals; nothing else."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in INERT_GLOBALS:
            return Inert
        if (module, name) in (("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar")):
            return _scalar
        return super().find_class(module, name)


def safe_unpickle(path: Path, unpickler: type[pickle.Unpickler] = SB2Unpickler) -> Any:
    """The object tree of an SB2 pickle, placeholders for library objects; refusals are one BenchError line.
    ``unpickler`` is a restricted unpickler with more known names (the literature victims' ``LitUnpickler``)."""
    try:
        return unpickler(io.BytesIO(path.read_bytes()), encoding="latin1").load()
    except pickle.UnpicklingError as err:
        raise BenchError(f"{path}: {err}" if "refusing" in str(err) else f"{path}: refusing to unpickle: {err}") \
            from None
    except Exception as err:  # malformed data: EOFError, ValueError, TypeError, ...
        raise BenchError(f"{path}: refusing to unpickle a malformed file: {type(err).__name__}: {err}") from None


def _float_array(x: Any, what: str) -> np.ndarray:
    if type(x) is not np.ndarray or x.dtype.kind != "f":
        raise BenchError(f"{what} is not a float array ({type(x).__name__})")
    return x


def read_filter(path: Path) -> dict[str, np.ndarray]:
    """obs_mean, obs_var, obs_count from an ``obs_rms.pkl`` (a RunningMeanStd's state)."""
    obj = safe_unpickle(path)
    state = getattr(obj, "state", None) if isinstance(obj, Inert) else None
    if not isinstance(state, dict) or not {"mean", "var", "count"} <= set(state):
        raise BenchError(f"{path} is not a RunningMeanStd (mean, var, count)")
    count = state["count"]
    if not isinstance(count, (float, int, np.floating, np.integer)):
        raise BenchError(f"{path}: count is not a number ({type(count).__name__})")
    return {"obs_mean": _float_array(state["mean"], f"{path} mean").astype(np.float64),
            "obs_var": _float_array(state["var"], f"{path} var").astype(np.float64),
            "obs_count": np.asarray(float(count), np.float64)}


def read_model(path: Path, g: AdvGame) -> dict[str, np.ndarray]:
    """The policy variables of a ``model.pkl`` (``params[0]``) or a flat ``model.npy``, named (``checked``
    verifies their shapes)."""
    want = shapes(g)
    if path.suffix == ".npy":
        flat = read_zoo_array(path)
        sizes = [int(np.prod(want[k])) for k in POLICY_ARRAYS]
        if flat.size != sum(sizes):
            raise BenchError(f"{path} holds {flat.size} values; {g.game}'s SB2 MlpPolicy has {sum(sizes)}")
        parts = np.split(flat, np.cumsum(sizes)[:-1])
        return {k: p.reshape(want[k]) for k, p in zip(POLICY_ARRAYS, parts)}
    obj = safe_unpickle(path)
    params = obj[1] if isinstance(obj, tuple) and len(obj) == 2 and isinstance(obj[1], list) else None
    arrays = params[0] if params and isinstance(params[0], list) else None
    if arrays is None or len(arrays) != len(POLICY_ARRAYS):
        raise BenchError(f"{path} is not an SB2 model.pkl whose params[0] holds the {len(POLICY_ARRAYS)} "
                         "MlpPolicy variables")
    return {k: _float_array(a, f"{path} {k}") for k, a in zip(POLICY_ARRAYS, arrays)}


def checked(tensors: dict[str, np.ndarray], g: AdvGame, what: str) -> dict[str, np.ndarray]:
    """Every array of the layout present with its shape, finite; extra arrays dropped."""
    out = {}
    for name, shape in shapes(g).items():
        if name not in tensors:
            raise BenchError(f"{what}: array {name!r} missing")
        a = np.asarray(tensors[name])
        if a.size != int(np.prod(shape)) or not np.all(np.isfinite(a)):
            raise BenchError(f"{what}: {name} has shape {a.shape} (expected {shape}) or non-finite values")
        out[name] = a.reshape(shape)
    return out


def adversary_meta(source: str, g: AdvGame, origin: str) -> dict[str, Any]:
    return {"kind": KIND, "game": g.game, "player": None, "trained_seat": g.seat, "source": source,
            "victim": f"zoo:{g.game}:v{g.victim_version}:{1 - g.seat}", "obs_size": g.obs_size,
            "act_size": g.act_size, "hidden": [64, 64], "origin": origin, "physics": "mujoco131",
            "obs_norm": "clip((obs - obs_mean) / sqrt(obs_var + 1e-8), -10, 10) (SB2 VecNormalize)"}


def save_adversary(tensors: dict[str, np.ndarray], source: str, game: str, out: Path, origin: str) -> Path:
    """Write ``<out>/<source>__<game>.{safetensors,json}``; returns the stem."""
    g = game_entry(game)
    path = Path(out) / stem(source, game)
    save_policy(path, checked(tensors, g, origin), adversary_meta(source, g, origin))
    return path


def adv_dirs() -> list[Path]:
    """Where adversary files are looked up: ``BENCH_ADV_DIR`` if set, else the importer's output folder under
    the default results root. A lookup path like ``BENCH_ZOO_DIR``, read where it is used: a job's own results
    root (a sandbox) does not hold adversaries, which must be readable where the job runs."""
    env = os.environ.get("BENCH_ADV_DIR")
    return [Path(env).expanduser()] if env else [default_root() / OUT_NAME]
