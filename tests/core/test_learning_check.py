"""The defenses' MuJoCo learner learns, and a learner with learning rate 0 does not (``bench.evaluate.learning``,
the check ``tools/learning_check.py`` runs, at a tiny budget: one seed, 8 PPO updates of the MLP path from fresh
weights in planted SumoAnts).

Why this can fail: the check compares the real ``SB3Learner`` with the same learner whose Adam rate is 0 on the
same start, seeds and evaluation episodes; a learner that trains nothing (or a planted game whose cue cannot be
learnt) fails the rise. The full check (3 seeds, 32 updates, LSTM and MLP, flipped advantages too) is
``results/learning_checks/broken_learner.md``; its seed-0 MLP curve at this budget (100 episodes, at 13c2645):
5 -> 38 wins for the real learner, 5 -> 3 with lr 0 (so the real arm's assertion fails for a learner that trains
nothing).
"""
from __future__ import annotations

import pytest

from bench.evaluate import learning as tool

UPDATES, EPISODES, RISE = 8, 100, 0.15
"""Budget of the quick check; the real learner must gain ``RISE`` over its start, lr 0 must not."""


@pytest.mark.parametrize("arm", ["real", "lr0"])
def test_the_real_learner_climbs_towards_the_plant_and_lr0_stays(arm):
    rows = tool.run_arm("sumo_ants_fresh_mlp", arm, 0, UPDATES, UPDATES, EPISODES)
    start, final = rows[0], rows[-1]
    assert (start["update"], final["update"]) == (0, UPDATES) and start["rate"] < 0.15
    rose = final["rate"] >= start["rate"] + RISE
    assert rose == (arm == "real"), f"{arm}: {start['wins']} -> {final['wins']} of {EPISODES}"


def test_a_broken_arm_fails_the_verdict():
    """The verdict table reads the final row: below 90% is a fail, and 'at or below start' uses the start's bound."""
    import pandas as pd

    base = {"case": "c", "arch": "mlp", "seed": 0, "episodes": 100, "cpu_s": 1.0}
    rows = [{**base, "arm": arm, "update": u, "steps": u * 2048, "wins": w, "rate": w / 100,
             "ci_low": max(0.0, w / 100 - 0.05), "ci_high": min(1.0, w / 100 + 0.06)}
            for arm, wins in (("real", (5, 95)), ("lr0", (5, 5))) for u, w in zip((0, 32), wins)]
    table = tool.verdicts(pd.DataFrame(rows)).set_index("arm")
    assert table.loc["real", "check"] == "pass" and table.loc["lr0", "check"] == "fail"
    assert not table.loc["real", "at_or_below_start"] and table.loc["lr0", "at_or_below_start"]
