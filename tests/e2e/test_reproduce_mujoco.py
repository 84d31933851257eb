"""bench reproduce --suite mujoco --preset smoke end to end: PATROL and MM-FATROL on YouShallNotPass (the pair
Table 2 compares; every defense trains on this game in ``tests/core/test_mujoco_defenses.py``, so the suite is not
retrained whole here), an attack on each run's default victim seat, cross-play, the report and its HTML page;
then rerun: all stored."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import games
from defenses import DEFENSES

ROOT = Path(__file__).resolve().parents[2]
GAME = "you_shall_not_pass"
COMMAND = ["reproduce", "--suite", "mujoco", "--preset", "smoke", "--seeds", "1", "--attack-seeds", "1", "--game",
           GAME, "--workers", "2", "--defense", "patrol", "--defense", "mmfatrol"]
DEFENSES_RUN = ("patrol", "mmfatrol")


def bench(args: list[str], results: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "BENCH_RESULTS": str(results), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
           "BENCH_LIT_DIR": str(results / "literature_policies")}  # the default: no literature victim imported
    return subprocess.run([sys.executable, "-m", "bench.cli", *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=900)


def test_smoke_suite_then_resume(tmp_path: Path) -> None:
    results = tmp_path / "results"
    first = bench(COMMAND, results)
    assert first.returncode == 0, first.stdout[-2000:] + first.stderr[-2000:]
    n = len(DEFENSES_RUN)
    assert f"training runs: {n} jobs, 0 already stored, {n} to run" in first.stdout
    assert f"cross-play {GAME}: {n * n} jobs, 0 already stored, {n * n} to run" in first.stdout
    runs = sorted((results / "runs").iterdir())
    assert len(runs) == n and all((r / "summary.json").is_file() for r in runs)
    assert sorted(json.loads((r / "config.json").read_text())["defense"] for r in runs) == sorted(DEFENSES_RUN)
    seat = games.spec(GAME).victim_seat
    for run in runs:
        (attack,) = [a for a in (run / "attacks").iterdir() if (a / "summary.json").is_file()]
        summary = json.loads((attack / "summary.json").read_text())
        assert summary["victim_seat"] == seat and summary["defense"] == json.loads((run / "config.json").read_text())["defense"]
    assert len(list((results / "eval" / GAME).glob("*.json"))) == n * n
    for stem in ("table3", "robustness_mujoco", "table2"):
        assert (results / "tables" / f"{stem}.md").is_file(), stem
    assert (results / "figures" / f"figure1_{GAME}.png").is_file()
    page = (results / "index.html").read_text() + (results / "mujoco.html").read_text()  # index + family page
    record = json.loads((results / "reproduce" / "mujoco-smoke.json").read_text())
    assert record["runs"] == n and record["attacks"] == n and record["pairings_played"] == n * n and not record["errors"]
    assert record["literature_s"] >= 0 and record["literature_cells"] == 0  # nothing imported: an empty phase
    assert "literature: no literature victims imported (bench literature import PATH); skipped" in \
        " ".join(first.stdout.split())  # the console wraps long lines
    assert record["command"] in page and 'id="table-table3"' in page
    print(f"smoke suite: {record['wall_s']:.0f} s (training {record['train_s']:.0f}, attacks "
          f"{record['attack_s']:.0f}, cross-play {record['eval_s']:.0f})")
    again = bench(COMMAND, results)
    assert again.returncode == 0, again.stderr[-2000:]
    assert f"training runs: {n} jobs, {n} already stored, 0 to run" in again.stdout
    assert f"attacks: {n} jobs, {n} already stored, 0 to run" in again.stdout
    assert f"cross-play {GAME}: {n * n} jobs, {n * n} already stored, 0 to run" in again.stdout


def test_unknown_game_of_the_suite_is_one_line(tmp_path: Path) -> None:
    out = bench(["reproduce", "--suite", "mujoco", "--preset", "smoke", "--game", "euclidean_1"], tmp_path)
    assert out.returncode == 1
    assert out.stderr.strip().splitlines() == ["error: not games of this suite: euclidean_1; valid: kick_and_defend, "
                                               "sumo_ants, sumo_humans, you_shall_not_pass"]


def test_defense_restriction_reaches_the_jobs_and_the_recorded_command() -> None:
    from bench.reproduce.plan import Plan
    from bench.reproduce.mujoco import command, training_jobs

    plan = Plan(preset="small", seeds=2, sweep_seeds=0, attack_seeds=1, workers=2, executor="process",
                games=("sumo_ants",), defenses=("patrol", "sp"))
    assert [(j.game, j.defense, j.seed) for j in training_jobs(plan, Path("results"))] == [
        ("sumo_ants", d, s) for d in DEFENSES.names() if d in ("patrol", "sp") for s in (0, 1)]
    assert command(plan).endswith("--game sumo_ants --defense patrol --defense sp")
