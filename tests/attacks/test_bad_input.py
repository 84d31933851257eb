"""Bad input to ``bench attack`` on MuJoCo victims is one clear BenchError line before any work, and default
victim seats are Gleave et al.'s."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from attacks.base import AttackConfig
from bench.core.errors import BenchError
from bench.core.store import default_root
from bench.jobs.attack import attack_job
from bench.jobs.targets import victim_ref, victim_target
from tests.attacks.helpers import fake_run, tiny, zero_policy_file
from tests.zoo import zoo_file

ZOO = "zoo:you_shall_not_pass:v1"


@pytest.fixture()
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def test_default_seats_are_gleaves_and_the_zoo_opponent_is_the_baseline():
    zoo_file("you-shall-not-pass__agent1_parameters-v1.npy")
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    t = victim_ref(None, ZOO, None, root=default_root())
    assert (t.seat, t.opponent_ref, t.tags["defense"]) == (1, "zoo:you_shall_not_pass:v1:0", "zoo")
    assert victim_ref(None, "zoo:sumo_ants:v1", None, root=default_root()).seat == 0
    assert victim_ref(None, ZOO, 0, root=default_root()).opponent_ref == "zoo:you_shall_not_pass:v1:1"


@pytest.mark.parametrize("run_ref, victim, player, needle", [
    (None, "zoo:no_such_game:v1", None, "no zoo agents for game"),
    (None, "missing_policy", None, "policy file missing"),
    ("no_such_run", None, None, "no run at"),
    (None, ZOO, 2, "player must be 0 or 1, got 2"),
    (None, None, None, "give --run RUN or --victim"),
])
def test_unknown_victims_and_seats_are_one_error(results, run_ref, victim, player, needle):
    with pytest.raises(BenchError, match=needle):
        victim_ref(run_ref, victim, player, root=default_root())


def test_victims_and_opponents_from_another_game(results):
    run = fake_run(results)
    with pytest.raises(BenchError, match="player must be 0 or 1, got -1"):
        victim_ref(run.id, None, -1, root=default_root())
    ants = zero_policy_file(results / "ant", "sumo_ants", 1)
    with pytest.raises(BenchError, match="opponent .*ant plays 'sumo_ants', not you_shall_not_pass"):
        victim_ref(run.id, None, 1, opponent=str(ants), root=default_root())
    meta = ants.with_suffix(".json")
    meta.write_text(meta.read_text().replace('"sumo_ants"', '"you_shall_not_pass"'))  # relabelled (the sha covers
    with pytest.raises(BenchError, match="observes 137 values; seat 1 of you_shall_not_pass observes 380"):  # weights)
        victim_ref(None, str(ants), None, root=default_root())
    blocker = zero_policy_file(results / "blocker", "you_shall_not_pass", 0)
    with pytest.raises(BenchError, match="plays seat 0, not seat 1"):
        victim_ref(None, str(blocker), 1, root=default_root())
    assert victim_ref(None, str(blocker), None, root=default_root()).seat == 0  # a loose file's own seat, no baseline
    assert victim_target(None, str(blocker), None, root=default_root()).opponent is None
    with pytest.raises(BenchError, match="runs on euclidean games, not on you_shall_not_pass"):
        attack_job(victim_ref(run.id, None, None, root=default_root()), "ppo", AttackConfig(**tiny()), default_root())
    with pytest.raises(BenchError, match="unknown value_diff params"):
        attack_job(victim_ref(run.id, None, None, root=default_root()), "value_diff",
                   AttackConfig(**tiny(objective="own")), default_root())
    assert not (run.path / "attacks").exists() or not any((run.path / "attacks").iterdir())


def test_the_cli_says_it_in_one_line(tmp_path):
    env = {**os.environ, "BENCH_RESULTS": str(tmp_path / "results")}
    out = subprocess.run([sys.executable, "-m", "bench.cli", "attack", "--victim", ZOO, "--player", "3"],
                         cwd=Path(__file__).resolve().parents[2], env=env, capture_output=True, text=True, timeout=300)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 1 and lines == ["error: player must be 0 or 1, got 3"], out.stderr
