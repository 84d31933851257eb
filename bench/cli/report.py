"""``bench report``: tables, figures and index.html from the stored runs, or a check of a committed folder."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from bench.cli.display import console


def report(
    folder: Optional[str] = typer.Argument(None, help="results folder (default: BENCH_RESULTS or results/)"),
    check: bool = typer.Option(False, "--check", help="recompute the folder's tables from its runs and fail on "
                               "any differing cell, writing nothing"),
) -> None:
    """Regenerate tables, figures and index.html from the stored runs and evaluations (never trains)."""
    from bench.core.store import default_root
    from bench.report.check import run_report

    run_report(Path(folder) if folder else default_root(), check, console)
