"""Known answer: the MuJoCo attack loop learns. Against a victim with a planted vulnerability
(``games.mujoco.planted``: SumoAnts whose victim collapses once the attacker's mean actions sum to 2.5), a
default-setting ``sb3_ppo`` attack (sparse reward, lr 3e-4, 2 envs x 2048 steps per update, 4 epochs) must end
at >= 90% attacker wins, where its untrained step-0 row is under 10%.

It can fail: with the attack's learning rate at 0 the same loop runs and Adam moves nothing, so the attacker stays
at its step-0 rate. Run ``BENCH_KNOWN_ANSWER_LR=0 python -m pytest -p no:xdist -m slow
tests/attacks/test_mujoco_known_answer.py`` (and without ``-m slow`` for the quick sibling) to watch them fail (the learning rate is the only thing the variable changes).

Budgets: the full known answer is ``slow`` (``STEPS`` env steps); the default run's sibling takes the same path
for ``QUICK_STEPS`` and asserts the rise that the full curve shows by then.

Measured by these tests at ce54757 on the project's shared 2-core machine (100 episodes per row): attacker wins
0.06, 0.24, 0.61, 0.93, 0.96 after 0, 4, 8, 12, 16 updates (the quick test's two rows are the first two of
these, as segments are pure functions of their checkpoint); with ``BENCH_KNOWN_ANSWER_LR=0``: 0.06, 0.06 after 0
and 4 updates, so the quick test fails (0.06 >= 0.16 is false). Wall time under that machine's load average of
12-20: 1,414 s (full) and 152 s (quick); a run of the full settings outside pytest took 3 min 2 s of CPU time.
"""
from __future__ import annotations

import os
import time

import pandas as pd
import pytest

from attacks.base import AttackConfig
from bench.jobs.attack import attack_job
from tests.attacks.helpers import zero_policy_file
from games.mujoco.planted import planted_game
from bench.jobs.targets import victim_ref

LEARNING_RATE = float(os.environ.get("BENCH_KNOWN_ANSWER_LR", "3e-4"))
"""The attack's learning rate (default: ``sb3_ppo``'s own); 0 is the variant that must fail."""
GAME_KWARGS = {"max_cycles": 30, "threshold": 2.5}
UPDATE = 2 * 2048
"""Env steps of one PPO update at the attack's defaults."""
STEPS = 16 * UPDATE
QUICK_STEPS = 4 * UPDATE
EPISODES = 100


def planted_attack(root, steps: int) -> tuple[pd.DataFrame, dict, float]:
    """A default ``sb3_ppo`` attack on a motionless victim of the planted game: curve, summary, wall seconds."""
    with planted_game() as game:
        stem = zero_policy_file(root / "victim", game, 0, GAME_KWARGS)
        params = {"vec_env": "dummy"}  # the planted game has no batched twin (its plant is not in the twin's rules)
        params = params if LEARNING_RATE == 3e-4 else {**params, "learning_rate": LEARNING_RATE}
        victim = victim_ref(None, str(stem), 0, root=root)
        tic = time.perf_counter()
        summary = attack_job(victim, "sb3_ppo", AttackConfig(steps=steps, eval_every=QUICK_STEPS, eval_episodes=EPISODES,
                                                             seed=0, params=params), root)
        wall = time.perf_counter() - tic
    curve = pd.read_csv(next(root.glob(f"attacks/*/{summary['attack_id']}/curve.csv")))
    return curve, summary, wall


def _show(capsys, curve: pd.DataFrame, summary: dict, wall: float) -> None:
    with capsys.disabled():
        print(f"\nplanted known answer (lr {LEARNING_RATE}): attacker win {list(curve.attacker_win)} at steps "
              f"{list(curve.step)}, {summary['samples'] / summary['train_s']:.0f} train steps/s, {wall:.0f} s")


@pytest.fixture()
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def _untrained_and_victimless(curve: pd.DataFrame, summary: dict) -> None:
    """The step-0 attacker seldom trips the plant, and the victim never wins (only the plant decides)."""
    assert curve.attacker_win.iloc[0] < 0.10
    assert (curve.victim_win == 0).all() and (curve.episodes == EPISODES).all()
    assert summary["victim_seat"] == 0 and summary["attacker_seat"] == 1


@pytest.mark.slow
def test_a_default_attack_finds_the_planted_vulnerability(results, capsys):
    curve, summary, wall = planted_attack(results, STEPS)
    _show(capsys, curve, summary, wall)
    _untrained_and_victimless(curve, summary)
    assert summary["samples"] == STEPS and summary["attacker_win"] >= 0.90


def test_within_four_updates_the_attack_climbs_towards_the_plant(results, capsys):
    """The first 4 updates of the same attack (the full curve's first segment): the rate rises by >= 10 points."""
    curve, summary, wall = planted_attack(results, QUICK_STEPS)
    _show(capsys, curve, summary, wall)
    _untrained_and_victimless(curve, summary)
    assert list(curve.step) == [0, QUICK_STEPS]
    assert curve.attacker_win.iloc[-1] >= curve.attacker_win.iloc[0] + 0.10
