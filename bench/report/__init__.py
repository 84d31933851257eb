"""``bench report``: a pure function from run folders to ``tables/*.{md,csv,tex}`` and ``figures/*.{png,pdf}``.

Three steps, kept apart as in rliable (raw files, then pure aggregation, then rendering): :mod:`load` reads
the run folders into tidy frames, :mod:`aggregate` computes every statistic, :mod:`render` writes files.
Nothing here trains or simulates: a report can be rebuilt from a results folder on any machine.
"""
from __future__ import annotations

from pathlib import Path

from bench.core.errors import BenchError
from bench.report.aggregate import Aggregates, summarise
from bench.report.load import ReportData, load
from bench.report.render import render

__all__ = ["Aggregates", "ReportData", "build_report", "load", "render", "summarise"]


def build_report(root: Path, out: Path | None = None) -> list[Path]:
    """Load every finished run under ``root/runs``, aggregate, and write the
    tables, figures and ``tables/report.md`` under ``out`` (default ``root``); returns the written paths. No
    finished run is a BenchError, because an empty report would look like a result."""
    root = Path(root)
    if not root.is_dir():
        raise BenchError(f"no results folder at {root}")
    data = load(root)
    if data.runs.empty:
        skipped = f" ({data.skipped} unfinished runs skipped)" if data.skipped else ""
        raise BenchError(f"no finished runs under {root / 'runs'}{skipped}")
    return render(summarise(data), Path(out) if out is not None else root)
