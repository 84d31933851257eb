"""``bench report``: a pure function from run folders to ``tables/*.{md,csv,tex}``, ``figures/*.{png,pdf}``,
``tables/report.md`` and the HTML pages.

Three steps, kept apart as in rliable (raw files, then pure aggregation, then rendering), each split by game
family below this module: the shared ``bench.report.runs`` reads the runs once; ``euclidean/`` and ``mujoco/``
each load what only they have, aggregate it and render it into a ``Page``; this module joins the pages into the
files a reader opens. Neither family's package imports the other, and nothing below imports this one. Nothing
here trains or simulates: a report can be rebuilt from a results folder on any machine.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from bench.core.errors import BenchError
from bench.report.euclidean.aggregate import EuclideanAggregates
from bench.report.euclidean.aggregate import summarise as summarise_euclidean
from bench.report.euclidean.load import EuclideanData
from bench.report.euclidean.load import load as load_euclidean
from bench.report.euclidean.render import render as render_euclidean
from bench.report.files import write_text
from bench.report.html import write_html
from bench.report.mujoco.aggregate import MujocoAggregates
from bench.report.mujoco.aggregate import summarise as summarise_mujoco
from bench.report.mujoco.load import MujocoData
from bench.report.mujoco.load import load as load_mujoco
from bench.report.mujoco.render import render as render_mujoco
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES
from bench.report.provenance import provenance
from bench.report.runs import load_runs
from bench.report.writers import report_markdown, write_table


@dataclass(frozen=True)
class ReportData:
    """Everything the report knows, as frames; nothing downstream opens a file."""

    runs: pd.DataFrame
    """One row per finished run of either family (``bench.report.runs``)."""
    skipped: int
    """Run folders without ``summary.json`` (unfinished), left out of every frame."""
    provenance: pd.DataFrame
    """What made each result (reproductions, runs, attacks, cross-play), for the HTML index."""
    euclidean: EuclideanData
    mujoco: MujocoData


@dataclass(frozen=True)
class Aggregates:
    """Every aggregate of the report: each family's, and what the index shows."""

    runs: int
    skipped: int
    provenance: pd.DataFrame
    euclidean: EuclideanAggregates
    mujoco: MujocoAggregates


def load(root: Path) -> ReportData:
    """Read every finished run under ``root/runs`` once, then each family's own files."""
    root = Path(root)
    stored = load_runs(root)
    mujoco = load_mujoco(root, stored)
    return ReportData(runs=stored.runs, skipped=stored.skipped,
                      provenance=provenance(root, stored.finished, mujoco.provenance),
                      euclidean=load_euclidean(stored), mujoco=mujoco)


def summarise(data: ReportData, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> Aggregates:
    """Every aggregate, family by family, from the loaded frames."""
    return Aggregates(runs=len(data.runs), skipped=data.skipped, provenance=data.provenance,
                      euclidean=summarise_euclidean(data.euclidean, resamples=resamples, seed=seed),
                      mujoco=summarise_mujoco(data.mujoco, resamples, seed))


def render(agg: Aggregates, root: Path) -> list[Path]:
    """Write every table and figure under ``root/tables`` and ``root/figures``, then ``report.md`` and the HTML
    pages; returns the written paths (tables, figures, report.md, HTML)."""
    root = Path(root)
    pages = [render_euclidean(agg.euclidean, root / "figures"), render_mujoco(agg.mujoco, root / "figures")]
    written = [p for page in pages for table in page.tables for p in write_table(table, root / "tables")]
    written += [p for page in pages for paths in page.figures.values() for p in paths]
    written.append(write_text(root / "tables" / "report.md", report_markdown(pages, agg.runs, agg.skipped)))
    summary = f"{agg.runs} finished runs" + (f" ({agg.skipped} unfinished skipped)." if agg.skipped else ".")
    return written + write_html(root, pages, agg.provenance, summary)


def build_report(root: Path, out: Path | None = None) -> list[Path]:
    """Load every finished run under ``root/runs``, aggregate, and write the
    tables, figures and ``tables/report.md`` under ``out`` (default ``root``); returns the written paths. A
    folder of attacks on victims that are no run (``attacks/<victim tag>/``, e.g. a literature-length attack on a
    zoo agent) is reported too, and so is a folder of literature victims' cells (``bench literature control|crossplay``:
    ``cells/``, ``crossplay/``, or a reproduction's ``literature/cells/``). Nothing finished at all is a BenchError, because an empty report would look like
    a result."""
    root = Path(root)
    if not root.is_dir():
        raise BenchError(f"no results folder at {root}")
    data = load(root)
    if data.runs.empty and data.mujoco.attacks.empty and data.mujoco.literature.empty:
        skipped = f" ({data.skipped} unfinished runs skipped)" if data.skipped else ""
        raise BenchError(f"no finished runs under {root / 'runs'}{skipped}")
    return render(summarise(data), Path(out) if out is not None else root)
