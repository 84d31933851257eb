"""One writer: a job that runs where the driver's files are not (a Ray worker on another node) reads its inputs
from, and writes its outputs to, a private results root, and the driver writes what changed into the run store.

A job's ``mounts`` name the driver files it needs (a partial run to resume, the victim it attacks), as
paths inside the sandbox's results root; the driver packs them (``pack``), the worker unpacks them into a fresh
temporary folder, runs the job with that folder as its results root (its ``SANDBOX_ROOT`` argument becomes the
folder's path: the root is an argument, never the environment, ``sandboxed``), and returns the job's value
with every file it created or changed and every mounted file it deleted; the driver applies them (``apply``),
finished-markers last, so a driver killed mid-write leaves a run that resumes rather than one that looks done.
So a cluster needs no shared filesystem, and no two processes ever write the same run folder.
"""
from __future__ import annotations

import dataclasses
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from bench.core.errors import BenchError
from bench.core.policy import atomic_write_bytes

LAST = ("checkpoint.json", "summary.json")
"""Files a reader takes as 'this state is complete': written after every other file of their folder."""


@dataclass(frozen=True)
class InSandbox:
    """A job argument that names a path inside the sandbox; the worker replaces it by the real path."""

    rel: str


SANDBOX_ROOT = InSandbox("")
"""The job argument that becomes the sandbox's own results root (a job's ``root``)."""


def real_root(root: Path | InSandbox, job: str) -> Path:
    """A job's results root as a real path: a sandboxed job's ``InSandbox`` root is made real before it runs
    (``sandboxed``), so one still unresolved where the job reads files is its caller's error, said in one line."""
    if isinstance(root, InSandbox):
        raise BenchError(f"a {job} job's results root was not unpacked in its sandbox")
    return Path(root)


@dataclass(frozen=True)
class Shipped:
    """What a sandboxed job returns: its value, the files it wrote (relative path -> bytes), those it deleted."""

    value: Any
    changed: dict[str, bytes]
    deleted: tuple[str, ...]


def pack(mounts: dict[str, Path]) -> dict[str, bytes]:
    """The bytes of every file under each mounted driver path (missing paths ship nothing)."""
    files: dict[str, bytes] = {}
    for rel, src in mounts.items():
        src = Path(src)
        if src.is_file():
            files[rel] = src.read_bytes()
        elif src.is_dir():
            for path in sorted(p for p in src.rglob("*") if p.is_file()):
                files[f"{rel}/{path.relative_to(src).as_posix()}"] = path.read_bytes()
    return files


def _snapshot(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def sandboxed(fn: Callable[..., Any], args: tuple, files: dict[str, bytes]) -> Shipped:
    """Run ``fn(*args)`` against a private results root holding ``files``; return what it changed.

    The root reaches the job as an argument (``SANDBOX_ROOT``, or any ``InSandbox`` path), so jobs sandboxed side
    by side in one process never share a root."""
    with tempfile.TemporaryDirectory(prefix="bench-job-") as tmp:
        root = Path(tmp)
        for rel, data in files.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
        value = fn(*(_real(a, root) for a in args))
        after = _snapshot(root)
    changed = {rel: data for rel, data in after.items() if files.get(rel) != data}
    return Shipped(value, changed, tuple(rel for rel in files if rel not in after))


def _real(arg: Any, root: Path) -> Any:
    """``arg`` with its ``InSandbox`` paths made real: the argument itself, or a field of a job dataclass."""
    if isinstance(arg, InSandbox):
        return root / arg.rel
    if dataclasses.is_dataclass(arg) and not isinstance(arg, type):
        found = {f.name: root / v.rel for f in dataclasses.fields(arg) if isinstance(v := getattr(arg, f.name),
                                                                                     InSandbox)}
        return dataclasses.replace(arg, **found) if found else arg
    return arg


def _target(rel: str, mounts: dict[str, Path], root: Path | None) -> Path:
    """Where a sandbox path lives on the driver: under the mount it belongs to, else under the driver's results
    root (a job given none may write only inside its mounts)."""
    for prefix, src in sorted(mounts.items(), key=lambda m: -len(m[0])):
        if rel == prefix or rel.startswith(prefix + "/"):
            return Path(src) / rel[len(prefix):].lstrip("/") if rel != prefix else Path(src)
    if root is None:
        raise BenchError(f"a job without a results root wrote {rel}, outside the files it named")
    return Path(root) / rel


def apply(shipped: Shipped, mounts: dict[str, Path], root: Path | None) -> Any:
    """Write a job's changes into the driver's store ``root`` (completion markers last, then deletions); its
    value."""
    order = sorted(shipped.changed, key=lambda rel: (rel.rsplit("/", 1)[-1] in LAST, rel))
    for rel in order:
        atomic_write_bytes(_target(rel, mounts, root), shipped.changed[rel])
    for rel in shipped.deleted:
        path = _target(rel, mounts, root)
        path.unlink(missing_ok=True)
        parent = path.parent
        if parent.name.startswith("checkpoint-") and parent.is_dir() and not any(parent.iterdir()):
            shutil.rmtree(parent, ignore_errors=True)
    return shipped.value
