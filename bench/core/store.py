"""The run store: the only code that reads or writes ``results/``.

One folder per run under ``results/runs/<run_id>/``:
``config.json`` (resolved config), ``meta.json`` (git commit, package versions, seed, host, start/end),
``metrics.csv`` (deterministic rows, one per iteration), ``timings.csv`` (wall seconds, kept apart because
they are never reproducible), ``checkpoint/`` (the last complete iteration), ``victims/`` (exported output
policies), ``summary.json`` and ``attacks/``. Every write is atomic (temp file + rename).
"""
from __future__ import annotations

import io
import json
import os
import platform
import shutil
import subprocess
import time
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd

from bench.core.errors import BenchError
from bench.core.policy import atomic_write_bytes

PACKAGES = ("numpy", "torch", "gymnasium", "pettingzoo", "mujoco", "stable-baselines3", "pandas")


ROOT_VARIABLE = "BENCH_RESULTS"


def default_root() -> Path:
    """``$BENCH_RESULTS`` or ``./results``: read by the command line (and by the few library entry points no
    caller gives a root) once, then passed down as a value. Nothing assigns the variable, so two roots in one
    process (two sandboxed jobs, two measurements) never see each other's."""
    return Path(os.environ.get(ROOT_VARIABLE, "results"))


def write_json(path: Path, data: Any) -> None:
    atomic_write_bytes(path, json.dumps(data, indent=2, sort_keys=True, default=str).encode())


def read_json(path: Path) -> Any:
    """Parse a JSON file; a missing or corrupt file is a BenchError."""
    if not path.is_file():
        raise BenchError(f"missing file: {path}")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise BenchError(f"corrupt file {path}: {err}") from None


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    buf = io.StringIO()
    pd.DataFrame(rows).to_csv(buf, index=False)
    atomic_write_bytes(path, buf.getvalue().encode())


def read_csv(path: Path) -> pd.DataFrame:
    if not path.is_file():
        raise BenchError(f"missing file: {path}")
    try:
        return pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise BenchError(f"corrupt file {path}: {err}") from None


SOURCE_ROOT = Path(__file__).resolve().parents[2]
"""The checkout the running code comes from (not the caller's working directory)."""


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(SOURCE_ROOT), *args], capture_output=True, text=True, timeout=5,
                             check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def source_revision() -> dict[str, Any]:
    """Commit of the code that runs and whether its tracked files differ from it (``dirty``); ``unknown``
    outside a git checkout (an installed wheel)."""
    commit = (_git("rev-parse", "HEAD") or "").strip()
    if not commit:
        return {"git_commit": "unknown", "git_dirty": None}
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"git_commit": commit, "git_dirty": None if status is None else bool(status.strip())}


def environment_meta() -> dict[str, Any]:
    """Git commit, package versions, host: what ``meta.json`` records about where a run came from."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {**source_revision(), "packages": versions, "python": platform.python_version(),
            "host": platform.node()}


def game_version(config: dict[str, Any]) -> int | None:
    """The rules version of the config's game (results of different versions must not be mixed); None where
    the config names no registered game."""
    import games

    try:
        return games.spec(str(config.get("game"))).version
    except games.UnknownGameError:
        return None


class Run:
    """One run folder."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    # -- layout ------------------------------------------------------------------------------------
    @property
    def id(self) -> str:
        return self.path.name

    def file(self, name: str) -> Path:
        return self.path / name

    @property
    def victims(self) -> Path:
        return self.path / "victims"

    def exists(self) -> bool:
        return self.file("config.json").is_file()

    # -- lifecycle ---------------------------------------------------------------------------------
    def create(self, config: dict[str, Any], seed: int) -> None:
        self.path.mkdir(parents=True, exist_ok=True)
        write_json(self.file("config.json"), config)
        write_json(self.file("meta.json"), {**environment_meta(), "game_version": game_version(config), "seed": seed,
                                            "started": time.time(), "ended": None})

    def config(self) -> dict[str, Any]:
        return read_json(self.file("config.json"))

    def meta(self) -> dict[str, Any]:
        return read_json(self.file("meta.json"))

    def finish(self, summary: dict[str, Any]) -> None:
        write_json(self.file("summary.json"), summary)
        meta = self.meta()
        meta["ended"] = time.time()
        write_json(self.file("meta.json"), meta)

    def summary(self) -> dict[str, Any] | None:
        return read_json(self.file("summary.json")) if self.file("summary.json").is_file() else None

    # -- rows --------------------------------------------------------------------------------------
    def append_row(self, metrics: dict[str, Any], timing: dict[str, Any]) -> None:
        """Append one iteration to ``rows.jsonl`` (cheap, so it can happen every iteration); a torn last
        line from a kill is dropped on resume, which trusts only rows up to the checkpoint."""
        with open(self.file("rows.jsonl"), "a") as fh:
            fh.write(json.dumps({"metrics": metrics, "timing": timing}) + "\n")

    def read_rows(self, count: int) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
        """The first ``count`` rows of ``rows.jsonl``; the file is truncated to them (atomically)."""
        lines = self.file("rows.jsonl").read_text().splitlines() if self.file("rows.jsonl").is_file() else []
        if len(lines) < count:
            raise BenchError(f"corrupt run {self.path}: rows.jsonl has {len(lines)} rows, checkpoint needs {count}")
        try:
            parsed = [json.loads(line) for line in lines[:count]]
        except json.JSONDecodeError as err:
            raise BenchError(f"corrupt run {self.path}: rows.jsonl: {err}") from None
        atomic_write_bytes(self.file("rows.jsonl"), "".join(line + "\n" for line in lines[:count]).encode())
        return [p["metrics"] for p in parsed], [p["timing"] for p in parsed]

    def write_tables(self, metrics: list[dict[str, Any]], timings: list[dict[str, Any]]) -> None:
        """``metrics.csv`` and ``timings.csv``, the tidy form that reports read."""
        write_csv(self.file("metrics.csv"), metrics)
        write_csv(self.file("timings.csv"), timings)

    def metrics(self) -> pd.DataFrame:
        return read_csv(self.file("metrics.csv"))

    def timings(self) -> pd.DataFrame:
        return read_csv(self.file("timings.csv"))

    # -- checkpoints -------------------------------------------------------------------------------
    def checkpoint_dir(self, iteration: int) -> Path:
        return self.path / f"checkpoint-{iteration:06d}"

    def commit_checkpoint(self, iteration: int) -> None:
        """Point ``checkpoint.json`` at a fully written folder, then drop older ones."""
        write_json(self.file("checkpoint.json"), {"iteration": iteration, "folder": self.checkpoint_dir(iteration).name})
        for old in self.path.glob("checkpoint-*"):
            if old != self.checkpoint_dir(iteration):
                shutil.rmtree(old, ignore_errors=True)

    def latest_checkpoint(self) -> tuple[int, Path] | None:
        if not self.file("checkpoint.json").is_file():
            return None
        ptr = read_json(self.file("checkpoint.json"))
        folder = self.path / str(ptr.get("folder", ""))
        if not folder.is_dir():
            raise BenchError(f"corrupt run {self.path}: checkpoint folder {folder.name} is missing")
        return int(ptr["iteration"]), folder


def run_path(root: Path, run_id: str) -> Path:
    """Where run ``run_id`` lives under the results root ``root``."""
    return Path(root) / "runs" / run_id


def open_run(ref: str, root: Path) -> Run:
    """A run by id (under ``root/runs``) or by path; missing or incomplete folders are a BenchError."""
    path = Path(ref)
    if not path.is_dir():
        path = run_path(root, ref)
    run = Run(path)
    if not run.exists():
        raise BenchError(f"no run at {ref!r} (looked for {path / 'config.json'})")
    return run


def list_runs(root: Path) -> list[Run]:
    """Run folders (those with a ``config.json``) under ``root/runs``, by id."""
    folder = Path(root) / "runs"
    if not folder.is_dir():
        return []
    return sorted((Run(p) for p in folder.iterdir() if (p / "config.json").is_file()), key=lambda r: r.id)
