"""Each game's rules live in one place: a rule changed there changes the single env and the batched twin alike.

The check (:func:`first_steps`) plays one seeded reset and one step on both paths and returns what each saw. With a
rule monkeypatched in its one place (Sumo's placement, Sumo's outcome), both paths move away from the unpatched
game and stay equal. The broken variant, a twin that keeps its own copy of the rules, is shown to be caught: under
the same patch it no longer agrees with the single env.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import games
from games.mujoco import sumo
from games.mujoco.batched import BatchedGame, batched
from games.mujoco.rules import Ends, T
from games.players import PLAYERS

GAME, SEED = "sumo_ants", 5


def first_steps(twin: BatchedGame | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """(single env, twin): first observation, first step's end reason and seat 0's reward, same seed and
    actions (a one-game twin of ``GAME`` unless one is given)."""
    env = games.make(GAME)
    twin = twin or batched(GAME, 1, threads=1)
    obs0 = env.reset(seed=SEED)[0][PLAYERS[0]]
    tobs0 = twin.reset(seeds=[SEED])[0][0]
    acts = [np.full((1, env.action_space(p).shape[0]), 0.3) for p in PLAYERS]
    _, rewards, _, _, infos = env.step({p: acts[i][0] for i, p in enumerate(PLAYERS)})
    res = twin.step(acts[0], acts[1])
    single = {"obs": obs0, "end": infos[PLAYERS[0]]["end_reason"], "reward": rewards[PLAYERS[0]]}
    return single, {"obs": tobs0, "end": res.info(0, 0, twin.END_REASONS)["end_reason"],
                    "reward": float(res.rewards[0, 0])}


def agree(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return bool(np.array_equal(a["obs"], b["obs"])) and a["end"] == b["end"] and a["reward"] == b["reward"]


def _placement_shifted(monkeypatch: pytest.MonkeyPatch) -> None:
    """Agent 0 starts 0.25 further from the centre: one edit to ``SumoRules.place``."""
    original = sumo.SumoRules.place

    def place(self: sumo.SumoRules, g: int, rng: np.random.Generator) -> None:
        original(self, g, rng)
        self.a.qpos[g, self.ix[0].root] -= 0.25
    monkeypatch.setattr(sumo.SumoRules, "place", place)


def _timeout_at_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every episode ends after its first step as a timeout draw: one edit to ``SumoRules.outcome``."""
    def outcome(self: sumo.SumoRules) -> Ends:
        ends = Ends.none(self.n)
        ends.set(np.ones(self.n, dtype=bool), sumo.TIMEOUT, (-1000.0, -1000.0), (T, T))
        return ends
    monkeypatch.setattr(sumo.SumoRules, "outcome", outcome)


@pytest.mark.parametrize("patch", [_placement_shifted, _timeout_at_once], ids=["placement", "outcome"])
def test_a_rule_changed_in_one_place_changes_both_paths(monkeypatch: pytest.MonkeyPatch, patch: Any) -> None:
    before, _ = first_steps()
    patch(monkeypatch)
    single, twin = first_steps()
    assert agree(single, twin)
    assert not agree(single, before)


def test_a_twin_with_its_own_copy_of_the_rules_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """The broken variant: the twin runs a copy of the Sumo rules taken before the patch, the single env the
    patched original; the same check then sees the two paths differ."""
    copy = type("CopiedSumoRules", (sumo.SumoRules,), dict(vars(sumo.SumoRules)))
    _timeout_at_once(monkeypatch)
    twin = batched(GAME, 1, threads=1)
    twin.rules = copy(twin.ref, twin.arrays)
    single, copied = first_steps(twin)
    assert single["end"] == "timeout" and copied["end"] is None
    assert not agree(single, copied)
