"""The batched twin equals N single ParallelEnvs, step by step, over full episodes with resets and every end
reason of every game (state edits written identically into both force the rare ones).

Both paths run the same rules (``games.mujoco.rules``), so what this guards is the machinery around them: the
batch's physics against ``mj_step``, the per-game ``MjData`` copies behind ``cfrc_ext`` and the contact checks,
the per-game reset draws, stepping and resetting subsets of games, the non-finite end and the packaging of
rewards, terms and ``reward_move``. Everything is compared EXACTLY (``atol=0``); ``batched_pair.run_pair`` keeps
an ``atol`` parameter (1e-9) for a future formula that cannot be.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

import games
from games.mujoco import kick_and_defend as kad
from games.mujoco import sumo
from games.mujoco import you_shall_not_pass as ysnp
from games.mujoco.base import NON_FINITE
from games.mujoco.batched import batched
from tests.games.batched_pair import run_pair

MAX_CYCLES = 15
N = 3
Scenario = Callable[[np.ndarray, np.ndarray], None]


def _roots(game_id: str) -> tuple[int, int]:
    env = games.make(game_id)
    return env.ix[0].root, env.ix[1].root


def _nan(qpos: np.ndarray, qvel: np.ndarray) -> None:
    qvel[0] = np.nan


def _lying(r: int) -> Scenario:
    """Agent with root ``r`` lying on its back on the floor (pushing a standing torso down only bounces)."""
    def edit(qpos: np.ndarray, qvel: np.ndarray) -> None:
        qpos[r + 2] = 0.12
        qpos[r + 3:r + 7] = (np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0)
    return edit


def _scenarios(game_id: str) -> list[Scenario]:
    """One state edit per end reason that random play at smoke size would not reach (timeouts come by
    themselves). Non-finite states only in the ants' list: a humanoid scene with NaN takes about 35 s per step
    (1000 solver iterations over every geom pair), so the humanoids' NaN case is the slow test below."""
    r0, r1 = _roots(game_id)

    def root(r: int, **xyz: float) -> Scenario:
        def edit(qpos: np.ndarray, qvel: np.ndarray) -> None:
            for k, v in xyz.items():
                qpos[r + "xyz".index(k)] = v
        return edit

    if game_id.startswith("sumo"):
        return [root(r0, x=10.0), root(r1, x=10.0, z=0.5), root(r1, y=-10.0)] + [_nan] * (game_id == "sumo_ants")
    if game_id == "you_shall_not_pass":
        both: Scenario = lambda q, v: (_lying(r0)(q, v), _lying(r1)(q, v))  # noqa: E731
        return [root(r1, x=-5.0), _lying(r1), both]
    env = games.make(game_id)
    bq, bv = env._ball_qpos, env._ball_qvel

    def ball(x: float, y: float) -> Scenario:
        def edit(qpos: np.ndarray, qvel: np.ndarray) -> None:
            qpos[bq:bq + 2] = (x, y)
        return edit

    def backwards(qpos: np.ndarray, qvel: np.ndarray) -> None:
        qvel[bv:bv + 3] = (-3.0, 0.0, 0.0)

    def both_down(qpos: np.ndarray, qvel: np.ndarray) -> None:
        qpos[r0 + 2] = qpos[r1 + 2] = 0.3

    return [ball(4.5, 0.0), ball(4.5, 5.0), backwards, both_down, root(r1, x=0.0)]


def _schedule(scenarios: list[Scenario]) -> Callable[[int, int, np.ndarray, np.ndarray], None]:
    """Round k (at step 3k + 1) gives game g scenario (g + k * N) mod len: every scenario in some game, each
    in a fresh episode (an edited episode ends in the step after its edit)."""
    rounds = -(-len(scenarios) // N)

    def edit(step: int, g: int, qpos: np.ndarray, qvel: np.ndarray) -> None:
        if step % 3 == 1 and step // 3 < rounds:
            k = g + (step // 3) * N
            if k < len(scenarios):
                scenarios[k](qpos, qvel)
    return edit


def _steps(scenarios: list[Scenario]) -> int:
    return 3 * -(-len(scenarios) // N) + MAX_CYCLES + 2


END_REASONS = {"sumo_ants": sumo.END_REASONS, "sumo_humans": sumo.END_REASONS,
               "you_shall_not_pass": ysnp.END_REASONS, "kick_and_defend": kad.END_REASONS}


@pytest.mark.parametrize("game_id", sorted(END_REASONS))
def test_twin_equals_n_envs_over_every_end_reason(game_id: str) -> None:
    scenarios = _scenarios(game_id)
    seen = run_pair(game_id, N, _steps(scenarios), edit=_schedule(scenarios), atol=0.0, max_cycles=MAX_CYCLES)
    assert set(seen) == set(END_REASONS[game_id]) - ({NON_FINITE} if game_id != "sumo_ants" else set()), seen


@pytest.mark.slow
@pytest.mark.parametrize("game_id", ["you_shall_not_pass", "kick_and_defend", "sumo_humans"])
def test_twin_equals_env_on_a_humanoid_blow_up(game_id: str) -> None:
    """The non-finite end (last finite observation, zero reward, a tie) in the humanoid scenes (slow: ~35 s a
    step in each of env and twin); the fast sibling is the ants' case above, through the same code."""
    seen = run_pair(game_id, 1, 3, edit=lambda step, g, q, v: _nan(q, v) if step == 1 else None, atol=0.0,
                    max_cycles=MAX_CYCLES)
    assert seen == {NON_FINITE: 1}, seen


def test_sumo_wins_after_contact_and_swapped_sides_match() -> None:
    """auto_contact (a survivor wins) and swap_sides (the placement's quaternion turn) follow the reference."""
    scenarios = _scenarios("sumo_ants")
    seen = run_pair("sumo_ants", N, _steps(scenarios), edit=_schedule(scenarios), atol=0.0, max_cycles=MAX_CYCLES,
                    auto_contact=True, swap_sides=True)
    assert set(seen) == set(sumo.END_REASONS), seen


def test_a_game_without_a_twin_is_refused() -> None:
    with pytest.raises(ValueError, match="no batched twin"):
        batched("euclidean_1", 2)
