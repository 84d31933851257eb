"""The narrow victim protocol and the safe policy file format (safetensors weights + JSON metadata).

Policies are shared between people, so files never hold pickles: tensors live in ``NAME.safetensors`` and
everything else (game, player, kind, architecture, sha256 of the weights) in ``NAME.json``. Loaders for each
``kind`` are registered here, so a new policy family adds one ``register_kind`` call.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np
from safetensors import SafetensorError
from safetensors.numpy import load as st_load
from safetensors.numpy import save as st_save

from bench.core.errors import BenchError


@runtime_checkable
class Policy(Protocol):
    """What an attacker or an evaluator may use of a frozen policy: actions for observations, nothing else."""

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Action for one observation (shape ``[obs_dim]``)."""
        ...

    def reset(self) -> None:
        """Start of an episode: clear any recurrent state."""
        ...


Loader = Callable[[dict[str, np.ndarray], dict[str, Any]], Policy]
_LOADERS: dict[str, Loader] = {}


def register_kind(kind: str, loader: Loader) -> None:
    """Declare how to rebuild a policy of ``kind`` from its tensors and metadata."""
    _LOADERS[kind] = loader


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write via a temp file in the same folder and rename, so readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_policy(stem: Path, tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Write ``stem.safetensors`` and ``stem.json``; ``meta`` must hold ``kind``; the sha256 is added."""
    if "kind" not in meta:
        raise ValueError("policy metadata needs a 'kind'")
    blob = st_save({k: np.ascontiguousarray(v) for k, v in tensors.items()})
    full = {**meta, "sha256": hashlib.sha256(blob).hexdigest(), "format": "safetensors+json/1"}
    atomic_write_bytes(stem.with_suffix(".safetensors"), blob)
    atomic_write_bytes(stem.with_suffix(".json"), json.dumps(full, indent=2, sort_keys=True).encode())


def read_policy_files(stem: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Tensors and metadata of a policy file pair, with the checksum verified; bad files raise BenchError."""
    stem = Path(str(stem).removesuffix(".json").removesuffix(".safetensors"))
    wpath, mpath = stem.with_suffix(".safetensors"), stem.with_suffix(".json")
    for p in (wpath, mpath):
        if not p.is_file():
            raise BenchError(f"policy file missing: {p}")
    try:
        meta = json.loads(mpath.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise BenchError(f"corrupt policy metadata {mpath}: {err}") from None
    blob = wpath.read_bytes()
    if not isinstance(meta, dict) or hashlib.sha256(blob).hexdigest() != meta.get("sha256"):
        raise BenchError(f"corrupt policy file {wpath}: sha256 does not match {mpath.name}")
    try:
        tensors = st_load(blob)
    except (SafetensorError, ValueError) as err:
        raise BenchError(f"corrupt policy weights {wpath}: {err}") from None
    return tensors, meta


def load_policy(stem: Path) -> Policy:
    """Rebuild a policy from its file pair, dispatching on ``meta['kind']``."""
    return load_policy_with_meta(stem)[0]


def load_policy_with_meta(stem: Path) -> tuple[Policy, dict[str, Any]]:
    """The policy and its metadata, reading the files once."""
    tensors, meta = read_policy_files(stem)
    kind = meta.get("kind")
    if kind not in _LOADERS:
        _import_kind_plugins()
    if kind not in _LOADERS:
        raise BenchError(f"unknown policy kind {kind!r} in {stem}; known: {', '.join(sorted(_LOADERS))}")
    try:
        return _LOADERS[kind](tensors, meta), meta
    except (KeyError, ValueError) as err:
        raise BenchError(f"policy file {stem} does not match its kind {kind!r}: {err}") from None


_KIND_MODULES = ("bench.core.gaussian", "bench.zoo.policy", "bench.core.sb3_learner")


def _import_kind_plugins() -> None:
    import importlib

    for name in _KIND_MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name != name:
                raise
