"""The CLI on Ray: a reproduction through Ray writes the same files as runs made in this process (Ray's workers
return them and the bench process writes them); attack seeds as jobs; a bad RAY_ADDRESS is one line."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("ray")

TINY = ("reproduce", "--preset", "smoke", "--seeds", "1", "--sweep-seeds", "1", "--attack-seeds", "1",
        "--game", "euclidean_1")
NOT_REPRODUCIBLE = "__sp_a3c__"  # A3C with 2 asynchronous workers depends on scheduling (docs/definitions.md)


def bench(*args: str, root: Path, env: dict | None = None, check: bool = True) -> subprocess.CompletedProcess:
    full = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}  # a local Ray unless the test says
    full.update({"BENCH_RESULTS": str(root), "COLUMNS": "200", **(env or {})})
    out = subprocess.run([sys.executable, "-m", "bench.cli", *args], cwd=root.parent, env=full, capture_output=True,
                         text=True, timeout=600)
    if check:
        assert out.returncode == 0, out.stdout + out.stderr
    return out


def files(root: Path) -> dict[str, bytes]:
    """Every deterministic file of the runs (metrics, configs, victims, attack results)."""
    out = {}
    for path in sorted((root / "runs").rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_file() and NOT_REPRODUCIBLE not in rel and path.name not in ("meta.json", "timings.csv",
                                                                                 "rows.jsonl", "summary.json"):
            out[rel] = path.read_bytes()
    return out


def test_reproduce_on_ray_writes_what_serial_runs_write(tmp_path, monkeypatch):
    """Ray's workers return the files and the bench process writes them: the same files as runs made here."""
    root = tmp_path / "ray" / "results"
    root.mkdir(parents=True)
    assert "total wall time" in bench(*TINY, "--executor", "ray", root=root).stdout
    from bench.core.exec.executors import make_executor
    from bench.jobs.mapping import run_jobs
    from bench.jobs.training import train_job
    from bench.reproduce.euclidean import training_jobs
    from bench.reproduce.plan import Plan

    here = tmp_path / "here" / "results"
    jobs = training_jobs(Plan(preset="smoke", seeds=1, sweep_seeds=1, games=("euclidean_1",)), here)
    report = run_jobs(make_executor("serial"), train_job, [job.args() for job in jobs])
    assert not report.errors
    expected, on_ray = files(here), files(root)
    assert len(expected) > 50 and expected.keys() <= on_ray.keys()
    assert [k for k in expected if expected[k] != on_ray[k]] == []
    assert len(list((root / "runs").glob("*/attacks/*/summary.json"))) == 5 * 2 * 2  # 5 main-grid runs


def test_attack_seeds_as_jobs(tmp_path):
    root = tmp_path / "results"
    bench("run", "--defense", "patrol", "--game", "euclidean_1", "--preset", "smoke", root=root)
    (rid,) = [p.name for p in (root / "runs").iterdir()]
    out = bench("attack", "--run", rid, "--player", "1", "--attack", "ppo", "--preset", "smoke", "--seeds", "2",
                "--executor", "process", root=root).stdout
    assert "exploitability" in out
    summaries = sorted((root / "runs" / rid / "attacks").glob("ppo_p1_s*/summary.json"))
    assert [p.parent.name for p in summaries] == ["ppo_p1_s0", "ppo_p1_s1"]
    import pandas as pd

    from bench.core import exploit
    from games.euclidean import function_game

    done = [json.loads(p.read_text()) for p in summaries]
    victim = json.loads((root / "runs" / rid / "summary.json").read_text())["final"]["out_1_action"]
    exact = exploit.gap(function_game(1), 1, done[0]["victim_action"])
    assert done[0]["victim_action"] == pytest.approx(victim, abs=1e-6)  # the run's output, stored as float32
    assert [s["exploitability"] for s in done] == [exact, exact] and [s["seed"] for s in done] == [0, 1]
    curves = [pd.read_csv(p.parent / "curve.csv") for p in summaries]
    assert all((c.achieved_gap <= exact + 1e-12).all() for c in curves)  # no attacker beats the best response
    assert not curves[0].equals(curves[1])  # two seeds, two attackers


def test_unreachable_ray_address_is_one_line(tmp_path):
    root = tmp_path / "results"
    out = bench("run", "--defense", "sp", "--game", "euclidean_1", "--preset", "smoke", "--set", "executor=ray",
                root=root, env={"RAY_ADDRESS": "127.0.0.1:9"}, check=False)
    assert out.returncode == 1
    assert out.stderr.strip().count("\n") == 0 and "cannot reach the Ray cluster at RAY_ADDRESS=127.0.0.1:9" in out.stderr
