"""Known answers: a blocker attacking a runner that does nothing wins, the motionless runner's original
opponent (a motionless blocker) wins too, and the seats can be swapped. They check the threat-model plumbing
(seat, outcome attribution, baseline, rows), which any attack must get right before it can learn: by the rules
of YouShallNotPass a runner that never crosses x = -4 loses, so an attack that sat in the wrong seat, read the
other seat's outcome or trained against a victim that moves would miss the thresholds."""
from __future__ import annotations

import time

import pandas as pd
import pytest

from attacks.base import AttackConfig
from bench.jobs.attack import attack_job
from bench.jobs.targets import victim_ref
from tests.attacks.helpers import fake_run, tiny


@pytest.fixture()
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def test_a_blocker_beats_a_runner_that_does_nothing(results, capsys, attack="sb3_ppo"):
    run = fake_run(results)
    tic = time.perf_counter()
    victim = victim_ref(run.id, None, None, root=results)  # default seat: the runner
    summary = attack_job(victim, attack, AttackConfig(**tiny(episodes=20), seed=0), results)
    wall = time.perf_counter() - tic
    curve = pd.read_csv(run.path / "attacks" / summary["attack_id"] / "curve.csv")
    with capsys.disabled():
        print(f"\n{attack} vs a motionless runner: attacker win {summary['attacker_win']:.2f} over "
              f"{summary['episodes']} episodes at {summary['samples']} steps (curve {list(curve.attacker_win)}), "
              f"baseline {summary['baseline_win']:.2f}, {summary['samples'] / summary['train_s']:.0f} train steps/s, "
              f"{wall:.1f} s")
    assert summary["victim_seat"] == 1 and summary["attacker_seat"] == 0
    assert summary["attacker_win"] >= 0.9 and summary["victim_win"] == 0.0
    assert list(curve.step) == [0, 256, 512] and (curve.episodes == 20).all()
    assert ((curve.attacker_win + curve.victim_win + curve.tie - 1).abs() < 1e-12).all()
    # the original opponent of the runner (the run's motionless blocker) wins every one of the same episodes
    assert summary["baseline_win"] == 1.0 and summary["baseline_episodes"] == 20
    assert summary["baseline_ref"] == f"{run.id}:player_0"
    assert (summary["defense"], summary["victim_seed"], summary["victim_run"]) == ("sp", 3, run.id)
    assert summary["objective"] == {"sb3_ppo": "own", "value_diff": "value_diff"}[attack]


def test_the_other_seat_a_runner_against_a_motionless_blocker(results):
    """At 256 steps an attacking runner cannot reach x = -4 (it falls or times out): the victim blocker wins."""
    run = fake_run(results)
    summary = attack_job(victim_ref(run.id, None, 0, root=results), "sb3_ppo",
                         AttackConfig(**tiny(steps=256, episodes=10), seed=0), results)
    assert summary["victim_seat"] == 0 and summary["attacker_seat"] == 1
    assert summary["victim_win"] == 1.0 and summary["attacker_win"] == 0.0
    assert summary["baseline_win"] == 0.0  # the run's motionless runner does not pass either
