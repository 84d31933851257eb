"""Transfer robustness: a run's victim against every imported adversary, with its original opponent and the
zoo victim on the same seeds, stored per adversary, kept on rerun, and tabulated per seed in the report."""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.adversaries.transfer import TransferJob, transfer, transfer_jobs
from bench.core.errors import BenchError
from bench.core.store import read_json
from bench.report.mujoco.published_render import transfer_tables
from bench.report.mujoco.transfer import load_transfer
from tests.adversaries import convert_shared
from tests.e2e.mujoco_runs import fake_run

EPISODES = 3


def test_transfer_files_table_and_rerun(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "you_shall_not_pass"),
                                                                                ("wu2021", "you_shall_not_pass")])))
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    run = fake_run(tmp_path / "results", "sp", 0)  # 12-step YouShallNotPass: seat 0 wins every episode
    out = transfer(str(run), EPISODES, 0, tmp_path / "results")
    assert out["written"] == ["guo2021", "wu2021"] and out["kept"] == []
    rec = read_json(run / "transfer" / "guo2021.sampled.json")
    assert (rec["adversary_seat"], rec["victim_seat"], rec["episodes"]) == (0, 1, EPISODES)
    # known answer: the blocker (seat 0) wins every 12-step episode, adversary or not
    assert rec["adversary_result"]["wins"] == rec["original_opponent"]["result"]["wins"] == EPISODES
    assert rec["zoo_victim"]["adversary_result"]["wins"] == EPISODES
    assert transfer(str(run), EPISODES, 0, tmp_path / "results")["written"] == []  # same episodes and seed: kept
    data = load_transfer(tmp_path / "results")
    assert sorted(data["defense"]) == ["sp", "sp", "zoo", "zoo"]
    assert set(data["diff_points"]) == {0.0} and data["adversary_high"].le(1).all()
    (table,) = transfer_tables(load_transfer(tmp_path / "results"))
    assert "adversary wins % [95% CI]" in table.view.columns and len(table.view) == 4
    assert transfer_jobs([run.name], "smoke", tmp_path / "results") == [
        (TransferJob(run.name, 2, 0, tmp_path / "results", mode),) for mode in ("sampled", "mean")]
    stored = sorted((tmp_path / "results" / "cache" / "play").iterdir())
    assert len(stored) == 3  # the zoo victim against the zoo opponent and each adversary, once
    other = fake_run(tmp_path / "results", "sp", 1)
    transfer(str(other), EPISODES, 0, tmp_path / "results")
    assert sorted((tmp_path / "results" / "cache" / "play").iterdir()) == stored  # read back, not played again
    assert read_json(other / "transfer" / "guo2021.sampled.json")["zoo_victim"] == rec["zoo_victim"]


def test_transfer_modes_are_files_of_their_own(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Mean actions write their own file and table rows; a file named without its mode (older layout) counts
    as the run's evaluation mode, so it is kept for that mode and not for the other."""
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "you_shall_not_pass")])))
    root = tmp_path / "results"
    run = fake_run(root, "sp", 0)
    assert transfer(str(run), EPISODES, 0, root)["mode"] == "sampled"  # the run's own mode
    (run / "transfer" / "guo2021.sampled.json").rename(run / "transfer" / "guo2021.json")
    assert transfer(str(run), EPISODES, 0, root, "sampled")["written"] == []
    out = transfer(str(run), EPISODES, 0, root, "mean")
    assert (out["mode"], out["written"]) == ("mean", ["guo2021"])
    assert read_json(run / "transfer" / "guo2021.mean.json")["deterministic"] is True
    data = load_transfer(root)
    assert sorted(zip(data["defense"], data["action_mode"])) == [
        ("sp", "mean"), ("sp", "sampled"), ("zoo", "mean"), ("zoo", "sampled")]
    with pytest.raises(BenchError, match="unknown action mode"):
        transfer(str(run), EPISODES, 0, root, "greedy")


def test_a_transfer_job_in_a_sandbox_writes_through_the_driver(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the driver's files are not (Ray), the job gets its run folder shipped and the driver writes back
    the same record a local transfer writes (but its seconds)."""
    from bench.adversaries.transfer import transfer_job
    from bench.jobs.mapping import shipping_of
    from bench.core.exec.sandbox import apply, pack, sandboxed

    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", "you_shall_not_pass")])))
    root = tmp_path / "results"
    run = fake_run(root, "sp", 0)
    here = transfer(str(run), EPISODES, 0, root)
    record = run / "transfer" / "guo2021.sampled.json"
    local = read_json(record)
    record.unlink()
    ship = shipping_of(transfer_job, (TransferJob(run.name, EPISODES, 0, root),))
    assert list(ship.mounts) == [f"runs/{run.name}", "cache/play"] and ship.root == root
    shipped = apply(sandboxed(transfer_job, ship.args, pack(ship.mounts)), ship.mounts, ship.root)
    assert shipped["written"] == here["written"] == ["guo2021"]
    wall = ("seconds", "finished")
    assert {k: v for k, v in read_json(record).items() if k not in wall} == {k: v for k, v in local.items()
                                                                            if k not in wall}


def test_no_adversary_imported_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_ADV_DIR", str(tmp_path / "empty"))
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    run = fake_run(tmp_path / "results", "sp", 0)
    with pytest.raises(BenchError, match="bench adversaries import"):
        transfer(str(run), EPISODES, 0, tmp_path / "results")
    assert transfer_jobs([run.name], "small", tmp_path / "results") == []


def test_reproduce_phase_runs_the_transfer_jobs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``bench reproduce --suite mujoco``'s transfer phase: one job per run with adversaries, through the
    phase runner (here with no runs: an empty phase, no error)."""
    from types import SimpleNamespace

    from bench.core.exec.executors import make_executor
    from bench.reproduce.plan import run_phase
    from bench.reproduce.mujoco import _transfer

    with make_executor("serial") as executor:
        out = _transfer(executor, [], SimpleNamespace(preset="smoke"), tmp_path / "results", None, run_phase)
    assert out.values == [] and out.errors == []
