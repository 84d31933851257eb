"""``bench report --check``: a folder's tables recomputed from its runs; every differing cell is one line.

The committed report folders are checked as CI runs them; a tampered cell, a tampered Markdown line and a
missing file each fail, on a fabricated folder (seconds).
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pandas as pd
import pytest

from bench.core.errors import BenchError
from bench.report.build import build_report
from bench.report.check import check_report
from tests.report.test_report import table1_case

RESULTS = Path(__file__).resolve().parents[2] / "results"
COMMITTED = sorted(p.parent for p in RESULTS.rglob("tables") if (p.parent / "runs").is_dir())
"""Every committed report folder that keeps its runs (``results/reference`` joins once it holds runs)."""


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    table1_case(tmp_path)
    build_report(tmp_path)
    return tmp_path


def test_the_committed_report_folders_are_found() -> None:
    names = {p.relative_to(RESULTS).as_posix() for p in COMMITTED}
    assert {"sumo_ants_small", "mujoco_small/pairs_75aa8c2"} <= names


@pytest.mark.parametrize("root", COMMITTED, ids=lambda p: p.relative_to(RESULTS).as_posix())
def test_committed_tables_match_their_runs(root: Path, tmp_path: Path) -> None:
    for run in (root / "runs").iterdir():  # the files a reader needs to audit a run are kept
        assert {"config.json", "metrics.csv", "summary.json"} <= {p.name for p in run.iterdir()}, run
    copy = tmp_path / root.name
    shutil.copytree(root, copy)  # never write into the repository
    assert check_report(copy) == []


def test_an_untouched_folder_passes(folder: Path) -> None:
    assert check_report(folder) == []


def test_a_tampered_cell_fails_with_one_line_naming_it(folder: Path) -> None:
    path = folder / "tables" / "table1.csv"
    frame = pd.read_csv(path)
    frame.loc[0, "mmfatrol_updates_mean"] += 1
    frame.to_csv(path, index=False)
    out = check_report(folder)
    assert len(out) == 1 and out[0].startswith("table1.csv row 1 column mmfatrol_updates_mean: committed 81.0")


def test_a_tampered_markdown_line_and_a_missing_file_fail(folder: Path) -> None:
    md = folder / "tables" / "table1_reductions.md"
    md.write_text(md.read_text().replace("euclidean_1 |", "euclidean_1 (tampered) |", 1))
    (folder / "tables" / "k_sweep.csv").unlink()
    out = check_report(folder)
    assert any(line.startswith("table1_reductions.md line ") for line in out)
    assert "k_sweep.csv: not committed" in out


def test_the_command_exits_non_zero_with_one_line_per_cell(folder: Path, monkeypatch: pytest.MonkeyPatch,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    from bench.cli.app import main

    path = folder / "tables" / "table1.csv"
    path.write_text(path.read_text().replace("euclidean_1", "euclidean_9", 1))
    monkeypatch.setattr(sys, "argv", ["bench", "report", str(folder), "--check"])
    with pytest.raises(SystemExit) as exit_info:
        main()
    captured = capsys.readouterr()
    assert exit_info.value.code == 1
    assert "table1.csv row 1 column game: committed 'euclidean_9', recomputed 'euclidean_1'" in captured.out
    assert captured.err.startswith("error: 1 cells differ") and captured.err.count("\n") == 1


def test_a_folder_without_runs_is_one_clear_error(tmp_path: Path) -> None:
    (tmp_path / "tables").mkdir()
    with pytest.raises(BenchError, match="keeps no runs/ folder"):
        check_report(tmp_path)


def test_the_audit_copy_keeps_what_the_check_needs_and_no_weights(folder: Path, tmp_path: Path) -> None:
    from bench.report.check import audit_files, copy_audit_files

    run = next((folder / "runs").iterdir())
    (run / "checkpoint-000003").mkdir()
    (run / "checkpoint-000003" / "state.json").write_text("{}")
    (run / "victims").mkdir()
    (run / "victims" / "player_0.safetensors").write_bytes(b"weights")
    dest = tmp_path / "committed"
    copy_audit_files(folder, dest)
    names = {p.as_posix() for p in audit_files(dest)}
    assert not any("checkpoint" in n or n.endswith(".safetensors") for n in names)
    assert f"runs/{run.name}/metrics.csv" in names and f"runs/{run.name}/summary.json" in names
    assert check_report(dest) == []
