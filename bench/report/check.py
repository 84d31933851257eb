"""``bench report --check DIR``: recompute a committed report folder's tables from its runs and list every cell
that differs, so a reader can verify every figure without trusting whoever committed it.

The tables are rebuilt into a temporary folder from ``DIR``'s run files alone (``config.json``,
``metrics.csv``, ``summary.json``, attacks, cross-play; never trains), then every ``tables/*.csv`` is compared
cell by cell and every ``tables/*.md`` line by line with the committed one. Numbers match within
``RTOL``/``ATOL`` (a folder checked on another CPU or BLAS may differ in the last digits); text matches
exactly. A file only one side has is a difference too.
"""
from __future__ import annotations

import io
import math
import tempfile
from pathlib import Path

import pandas as pd
from rich.console import Console

from bench.core.errors import BenchError
from bench.report.build import build_report
from bench.report.mujoco.literature import CELL_FOLDERS, has_cells

RTOL = 1e-9
ATOL = 1e-12
"""Tolerance of numeric cells: float results may differ across CPUs in the 16th significant digit."""


def _cell_equal(a: object, b: object) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return str(a) == str(b)
    fa, fb = float(a), float(b)  # type: ignore[arg-type]
    if math.isnan(fa) or math.isnan(fb):
        return math.isnan(fa) and math.isnan(fb)
    return math.isclose(fa, fb, rel_tol=RTOL, abs_tol=ATOL)


def _plain(value: object) -> object:
    """A numpy scalar as the Python value it holds (so a message shows ``81.0``, not ``np.float64(81.0)``)."""
    return value.item() if hasattr(value, "item") else value


def _read(path: Path) -> pd.DataFrame:
    text = path.read_text()
    return pd.read_csv(io.StringIO(text), keep_default_na=True) if text.strip() else pd.DataFrame()


def csv_differences(name: str, committed: Path, rebuilt: Path) -> list[str]:
    """One line per differing cell (or shape) of one CSV table."""
    old, new = _read(committed), _read(rebuilt)
    if list(old.columns) != list(new.columns):
        gone, extra = sorted(set(old.columns) - set(new.columns)), sorted(set(new.columns) - set(old.columns))
        return [f"{name}: columns differ (committed only: {gone or '-'}; recomputed only: {extra or '-'})"]
    if len(old) != len(new):
        return [f"{name}: {len(old)} rows committed, {len(new)} recomputed"]
    out = []
    for i in range(len(old)):
        for column in old.columns:
            a, b = (_plain(v) for v in (old.at[i, column], new.at[i, column]))
            if not _cell_equal(a, b):
                out.append(f"{name} row {i + 1} column {column}: committed {a!r}, recomputed {b!r}")
    return out


def text_differences(name: str, committed: Path, rebuilt: Path) -> list[str]:
    old, new = committed.read_text().splitlines(), rebuilt.read_text().splitlines()
    out = [f"{name} line {i + 1}: committed {a!r}, recomputed {b!r}" for i, (a, b) in enumerate(zip(old, new)) if a != b]
    if len(old) != len(new):
        out.append(f"{name}: {len(old)} lines committed, {len(new)} recomputed")
    return out


def compare(committed: Path, rebuilt: Path) -> list[str]:
    """Every difference between two ``tables/`` folders (CSV cells, Markdown lines, missing files)."""
    names = {p.name for p in committed.glob("*.csv")} | {p.name for p in committed.glob("*.md")}
    names |= {p.name for p in rebuilt.glob("*.csv")} | {p.name for p in rebuilt.glob("*.md")}
    out: list[str] = []
    for name in sorted(names):
        a, b = committed / name, rebuilt / name
        if not a.is_file() or not b.is_file():
            out.append(f"{name}: {'not committed' if not a.is_file() else 'not recomputed'}")
        elif name.endswith(".csv"):
            out += csv_differences(name, a, b)
        else:
            out += text_differences(name, a, b)
    return out


AUDIT_SUFFIXES = (".json", ".csv", ".jsonl")
"""What a report is recomputed from: configs, summaries, metric rows, curves, cross-play records; never weights
(``.safetensors``, zip archives) nor checkpoints."""
RESUME_ONLY = ("rows.jsonl",)
"""Resume state (the rows a checkpoint replays), not a report input: 2 MB per Euclidean run, left out."""


def audit_files(root: Path) -> list[Path]:
    """The files of ``root`` (relative) that ``check_report`` needs: the report inputs under ``runs/``,
    ``attacks/``, ``eval/``, ``reproduce/`` and the literature cells (``cells/``, ``crossplay/``, and a
    reproduction's ``literature/cells/``, ``literature/crossplay/``), without checkpoint folders or weight files."""
    root = Path(root)
    out = []
    for top in ("runs", "attacks", "eval", "reproduce", *CELL_FOLDERS):
        for path in sorted((root / top).rglob("*")) if (root / top).is_dir() else []:
            rel = path.relative_to(root)
            if (path.is_file() and path.suffix in AUDIT_SUFFIXES and path.name not in RESUME_ONLY
                    and not any(p.startswith("checkpoint") for p in rel.parts)):
                out.append(rel)
    return out


def copy_audit_files(root: Path, dest: Path) -> int:
    """Copy ``audit_files(root)`` and ``root/tables`` to ``dest`` (a folder to commit); returns the file count."""
    import shutil

    files = audit_files(root) + [p.relative_to(root) for p in sorted((Path(root) / "tables").glob("*"))]
    for rel in files:
        (Path(dest) / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(Path(root) / rel, Path(dest) / rel)
    return len(files)


def check_report(root: Path) -> list[str]:
    """Rebuild ``root``'s tables from its runs (and literature cells) in a temporary folder; the differences,
    one line each."""
    root = Path(root)
    if not (root / "tables").is_dir():
        raise BenchError(f"{root} has no tables/ folder to check")
    if not (root / "runs").is_dir() and not has_cells(root):
        raise BenchError(f"{root} keeps no runs/ folder (nor literature cells): its tables cannot be recomputed")
    with tempfile.TemporaryDirectory(prefix="bench-check-") as tmp:
        build_report(root, out=Path(tmp))
        return compare(root / "tables", Path(tmp) / "tables")


def run_report(root: Path, check: bool, console: Console) -> None:
    """``bench report [DIR] [--check]``: write the report of ``root``, or print each differing cell and fail."""
    if not check:
        for path in build_report(root):
            console.print(str(path))
        return
    differences = check_report(root)
    for line in differences:
        console.print(line, markup=False, highlight=False, soft_wrap=True)
    if differences:
        raise BenchError(f"{len(differences)} cells differ from the tables recomputed from the runs")
    console.print("every table matches the one recomputed from its runs")
