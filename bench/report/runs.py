"""The stored runs -> tidy frames: the load step both game families share (``euclidean/``, ``mujoco/``).

Only this module reads the runs' own files (``summary.json``, ``config.json``, ``metrics.csv``,
``timings.csv``); each family's load step adds what only it has (Euclidean attacks, MuJoCo attacks and
cross-play) from the finished runs listed here, so every run folder is parsed once. Unfinished runs (no
``summary.json``) are skipped and counted, so a report built while runs are in flight says how much it left
out; a corrupt file is never skipped silently, it raises a BenchError that names the file.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from bench.core.errors import BenchError
from bench.core.store import Run, list_runs
from bench.report.basics import family_of, field, number

RUN_KEYS = ("run_id", "game", "defense", "seed", "K")
"""Columns that identify a run in every frame (so frames join on ``run_id``)."""
COSTS = ("iterations", "updates", "train_samples", "eval_samples", "wall_s")
"""Cost counters recorded to convergence (``conv_*``) and at the end of the run (``final_*``)."""
QUALITY = ("gap_x", "gap_y", "distance")
"""Final-iteration quality columns (exact exploitability and distance to the reference point)."""


@dataclass(frozen=True)
class Finished:
    """One finished run as the family load steps need it: its folder, resolved config and RUN_KEYS values."""

    run: Run
    config: dict[str, Any]
    keys: dict[str, Any]


@dataclass(frozen=True)
class StoredRuns:
    """Every finished run of a results folder, as frames, and the runs themselves for the family load steps."""

    runs: pd.DataFrame
    """One row per finished run: RUN_KEYS, family, schedule (c, a, m), criterion, convergence, costs, final quality."""
    metrics: pd.DataFrame
    """``metrics.csv`` rows joined with ``timings.csv`` on ``iteration``, plus RUN_KEYS."""
    skipped: int
    """Run folders without ``summary.json`` (unfinished), left out of every frame."""
    finished: tuple[Finished, ...] = ()
    """The finished runs, in the order of ``runs``."""

    def of(self, family: str) -> tuple[Finished, ...]:
        """The finished runs of one game family (those ``runs_of`` selects)."""
        ids = set(runs_of(self.runs, family)["run_id"])
        return tuple(f for f in self.finished if f.keys["run_id"] in ids)


def _costs(prefix: str, values: dict[str, Any], path: Path) -> dict[str, float]:
    """The COSTS counters of one summary section, prefixed (missing section: NaN)."""
    return {f"{prefix}_{c}": number(values.get(c), path, f"{prefix}.{c}") for c in COSTS}


def _schedule(config: dict[str, Any], path: Path) -> dict[str, Any]:
    """c, a, m as configured (m NaN = unrestricted), read from the resolved config, not from defaults."""
    dcfg = config.get("defense_cfg") or {}
    return {"c": number(dcfg.get("window"), path, "window"), "a": number(dcfg.get("acceleration"), path, "acceleration"),
            "m": number(dcfg.get("speed_limit"), path, "speed_limit")}


def run_record(run: Run, config: dict[str, Any], summary: dict[str, Any]) -> dict[str, Any]:
    """One tidy row for a finished run; K is the pool size the run actually used (SP reports 1)."""
    spath = run.file("summary.json")
    final = field(summary, "final", spath)
    converged = bool(field(summary, "converged", spath))
    conv = field(summary, "to_convergence", spath) if converged else {}
    criterion = summary.get("criterion") or {}
    record: dict[str, Any] = {
        "run_id": run.id, "game": str(field(summary, "game", spath)), "defense": str(field(summary, "defense", spath)),
        "family": family_of(str(field(summary, "game", spath))),
        "seed": int(number(field(summary, "seed", spath), spath, "seed")),
        "K": int(number(summary.get("pool_size", (config.get("defense_cfg") or {}).get("pool_size")), spath, "pool_size")),
        **_schedule(config, run.file("config.json")),
        "tol": number(criterion.get("tol", config.get("convergence_tol")), spath, "criterion.tol"),
        "patience": number(criterion.get("patience", config.get("convergence_patience")), spath, "criterion.patience"),
        "converged": converged, "converged_at": number(summary.get("converged_at"), spath, "converged_at"),
    }
    record.update(_costs("conv", conv, spath))
    stop = summary.get("stop") or {}
    record["stop_reason"] = str(stop.get("reason", "unknown"))
    windows = stop.get("abstained_windows")  # absent in runs made before the check
    if windows is not None and not (isinstance(windows, list) and len(windows) == 2):
        raise BenchError(f"corrupt file {spath}: 'stop.abstained_windows' is not a pair ({windows!r})")
    abstained, judged = windows or (None, None)
    record["stop_abstained"], record["stop_windows"] = number(abstained, spath, "stop"), number(judged, spath, "stop")
    machine = summary.get("machine") or {}
    record["cpus"] = number(machine.get("cpus"), spath, "machine.cpus")
    record["load5"] = number((machine.get("loadavg") or [None, None])[1], spath, "machine.loadavg")
    for rule, info in (summary.get("rules") or {}).items():  # the pair every output rule selects
        record[f"{rule}_converged"] = bool(field(info, "converged", spath))
        record.update(_costs(f"{rule}_conv", info.get("to_convergence") or {}, spath))
    record.update(_costs("final", {**final, "iterations": field(summary, "iterations", spath)}, spath))
    record.update({f"final_{q}": number(final.get(q), spath, f"final.{q}") for q in QUALITY})
    return record


def metric_rows(run: Run, keys: dict[str, Any]) -> pd.DataFrame:
    """``metrics.csv`` joined with the cumulative seconds of ``timings.csv``, tagged with the run's keys."""
    metrics, timings = run.metrics(), run.timings()
    for frame, name in ((metrics, "metrics.csv"), (timings, "timings.csv")):
        if "iteration" not in frame.columns:
            raise BenchError(f"corrupt file {run.file(name)}: no 'iteration' column")
    extra = [c for c in timings.columns if c == "iteration" or c not in metrics.columns]
    merged = metrics.merge(timings[extra], on="iteration", how="left")
    return merged.assign(**keys)[[*keys, *merged.columns]]


def concat_or_empty(parts: list[pd.DataFrame], columns: tuple[str, ...]) -> pd.DataFrame:
    """Concatenate, or an empty frame with the key columns so aggregation can filter it without checks."""
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=list(columns))


def load_runs(root: Path) -> StoredRuns:
    """Read every finished run under ``root/runs`` into tidy frames; count and skip unfinished ones."""
    records: list[dict[str, Any]] = []
    metrics: list[pd.DataFrame] = []
    finished: list[Finished] = []
    skipped = 0
    for run in list_runs(root):
        summary = run.summary()
        if summary is None:
            skipped += 1
            continue
        config = run.config()
        record = run_record(run, config, summary)
        keys = {k: record[k] for k in RUN_KEYS}
        records.append(record)
        finished.append(Finished(run, config, keys))
        metrics.append(metric_rows(run, keys))
    runs = pd.DataFrame(records) if records else pd.DataFrame(columns=list(RUN_KEYS))
    return StoredRuns(runs=runs, metrics=concat_or_empty(metrics, RUN_KEYS), skipped=skipped, finished=tuple(finished))


def runs_of(runs: pd.DataFrame, family: str) -> pd.DataFrame:
    """The loaded runs of one game family (a frame without a ``family`` column holds Euclidean runs)."""
    names = runs["family"] if "family" in runs else pd.Series("euclidean", index=runs.index)
    return runs[names.eq(family)]
