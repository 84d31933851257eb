"""The literature phase of ``bench reproduce --suite mujoco`` (``bench.literature.phase``): with one retrained
victim and its adversary imported (converted here from ``../shared``), it plans only what can play, writes the
positive-control cells under ``<root>/literature/cells/``, writes nothing new when called again (also through a
sandbox, as on Ray), and ``bench report`` of that root has the literature table; with nothing imported the
phase is empty and says so in one line. Smoke size: 2 episodes a cell, one game, three cells played in all."""
from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from rich.console import Console
from rich.progress import Progress

from bench.core.exec.executors import make_executor
from bench.reproduce.mujoco import _literature
from bench.reproduce.plan import run_phase
from tests.adversaries import convert_shared
from tests.literature import need_literature

GAME = "sumo_ants"
MODES = {GAME: "sampled", "kick_and_defend": "sampled"}
"""The reproduction's games; only sumo_ants has an adversary imported here."""
PLAN = SimpleNamespace(preset="smoke")


def _phase(root: Path) -> tuple[Any, list[str]]:
    """The phase over a serial executor; its value and the lines it printed."""
    out = io.StringIO()
    progress = Progress(console=Console(file=out, width=300))
    with make_executor("serial") as executor:
        report = _literature(executor, MODES, PLAN, root, progress, run_phase)
    return report, [line.strip() for line in out.getvalue().splitlines() if line.strip()]


def _import_victim(out: Path) -> None:
    from bench.literature.catalog import find_victim
    from bench.literature.importer import import_retrained, source_dir

    import_retrained(source_dir(need_literature(), "retrained"), find_victim("retrained", GAME, "guo2021:0"), out)


def _cells(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((root / "literature" / "cells").glob("*.json"))}


def test_phase_plays_the_imported_cells_once_and_the_report_reads_them(tmp_path: Path,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    from bench.literature.phase import ControlJob, control_job
    from bench.report.build import build_report
    from bench.report.check import check_report

    _import_victim(tmp_path / "lit")
    monkeypatch.setenv("BENCH_LIT_DIR", str(tmp_path / "lit"))
    monkeypatch.setenv("BENCH_ADV_DIR", str(tmp_path / "no_adversaries"))
    root = tmp_path / "results"
    empty, lines = _phase(root)
    assert empty.values == [] and empty.errors == [] and not (root / "literature").exists()
    assert lines[0] == ("literature: no retrained victim of these games whose adversary is imported (bench "
                        "adversaries import PATH); skipped")

    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", GAME)])))
    first, lines = _phase(root)
    assert first.errors == [] and first.values == [{"game": GAME, "adversary": "guo2021", "played": 2, "kept": 0}]
    assert "literature (positive control): 1 jobs, 0 already stored, 1 to run" in lines
    cells = _cells(root)
    assert sorted(cells) == [f"{GAME}__guo2021__{n}__sampled__n2__s0.json" for n in ("guo2021-0", "zoo")]
    again, lines = _phase(root)
    assert again.values == [{"game": GAME, "adversary": "guo2021", "played": 0, "kept": 2}]
    assert "literature (positive control): 1 jobs, 1 already stored, 0 to run" in lines
    assert _cells(root) == cells  # resumable: nothing rewritten

    written = {p.relative_to(root).as_posix() for p in build_report(root)}
    assert {"tables/literature_defenses.md", "figures/literature_defenses.png"} <= written
    table = (root / "tables" / "literature_defenses.md").read_text()
    assert "retrained vs guo2021, seed 0" in table and "Zoo agent (reference)" in table
    assert "`bench literature control --out DIR/literature --episodes 2 --seed 0 --mode sampled` " \
           "(literature/cells/)" in table
    assert check_report(root) == []

    # as on Ray: the job ships its stored cells, plays only the missing one, the driver writes it back
    from bench.core.exec.sandbox import apply, pack, sandboxed
    from bench.jobs.mapping import shipping_of

    retrained = root / "literature" / "cells" / f"{GAME}__guo2021__guo2021-0__sampled__n2__s0.json"
    local = json.loads(retrained.read_text())
    retrained.unlink()
    ship = shipping_of(control_job, (ControlJob(GAME, "guo2021", ("zoo", "guo2021:0"), 2, 0, "sampled", root),))
    assert sorted(pack(ship.mounts)) == [f"literature/cells/{GAME}__guo2021__zoo__sampled__n2__s0.json"]
    value = apply(sandboxed(control_job, ship.args, pack(ship.mounts)), ship.mounts, ship.root)
    assert value["played"] == 1
    wall = ("seconds", "load_1min")
    assert {k: v for k, v in json.loads(retrained.read_text()).items() if k not in wall} == \
        {k: v for k, v in local.items() if k not in wall}


def test_nothing_imported_is_an_empty_phase_and_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_LIT_DIR", str(tmp_path / "no_victims"))
    monkeypatch.setenv("BENCH_ADV_DIR", str(tmp_path / "no_adversaries"))
    report, lines = _phase(tmp_path / "results")
    assert report.values == [] and report.errors == []
    assert lines == ["literature: no literature victims imported (bench literature import PATH); skipped",
                     "literature (positive control): 0 jobs, 0 already stored, 0 to run"]


def test_the_phase_plays_in_the_runs_action_mode() -> None:
    """The mode comes from each game's run config (the MuJoCo learner evaluates in sampled actions)."""
    from bench.reproduce.mujoco import eval_modes, training_jobs
    from bench.reproduce.plan import Plan

    plan = Plan(preset="smoke", seeds=1, games=("sumo_ants", "kick_and_defend"), defenses=("sp",))
    jobs = training_jobs(plan, Path("results"))
    assert eval_modes(jobs) == {"kick_and_defend": "sampled", "sumo_ants": "sampled"}
    mean = [replace(j, overrides={"learner.eval_deterministic": True}) for j in jobs]
    assert eval_modes(mean) == {"kick_and_defend": "mean", "sumo_ants": "mean"}
