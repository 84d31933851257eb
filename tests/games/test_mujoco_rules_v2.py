"""The rule differences closed in rules version 2, each against the original gym_compete code's behaviour.

SumoAnts' control cost on the raw action; unit quaternions in the first observation; a non-finite state ending
the episode (``end_reason`` ``non_finite``, no NaN observation); the original's info-only ``reward_move`` edits;
and SumoHumans' ``swap_sides`` (not in the original: it tells a seat's advantage from a start side's).
"""
from __future__ import annotations

import numpy as np
import pytest

import games
from games.mujoco.base import NON_FINITE
from tests.games.test_mujoco_support import MUJOCO_IDS, freeze, zero_actions

P0, P1 = "player_0", "player_1"


def test_sumo_ants_cost_the_raw_action_humans_clip() -> None:
    for game_id, n, expected in (("sumo_ants", 8, -0.1 * 8 * 4.0), ("sumo_humans", 17, -0.1 * 17 * 0.16)):
        env = games.make(game_id)
        env.reset(seed=0)
        freeze(env)
        _, _, _, _, info = env.step({p: np.full(n, 2.0, dtype=np.float32) for p in (P0, P1)})
        assert info[P0]["reward_terms"]["ctrl_cost"] == pytest.approx(expected)


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_first_observation_has_unit_quaternions(game_id: str) -> None:
    env = games.make(game_id)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        for i in (0, 1):
            root = env.ix[i].root
            assert np.linalg.norm(env.data.qpos[root + 3:root + 7]) == pytest.approx(1.0, abs=1e-12)
        if game_id in ("sumo_ants", "sumo_humans", "you_shall_not_pass"):  # absolute own qpos is observed
            assert np.linalg.norm(obs[P0][3:7]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_a_non_finite_state_ends_the_episode_cleanly(game_id: str) -> None:
    env = games.make(game_id)
    first, _ = env.reset(seed=0)
    env.data.qvel[env.ix[1].qvel.start] = np.nan
    obs, rewards, terms, truncs, infos = env.step(zero_actions(env))
    assert all(terms.values()) and not any(truncs.values()) and env.agents == []
    for p in (P0, P1):
        assert infos[p]["end_reason"] == NON_FINITE and infos[p]["outcome"] == "tie"
        assert rewards[p] == 0.0 and np.isfinite(obs[p]).all()
        np.testing.assert_array_equal(obs[p], first[p])  # the last finite observation
    assert env.reset(seed=1)[0][P0].shape == first[P0].shape and env.agents  # the next episode is normal


def _move(env, actions=None) -> tuple[dict, dict]:
    _, _, _, _, infos = env.step(actions or zero_actions(env))
    dense = {p: sum(v for k, v in infos[p]["reward_terms"].items() if k != "sparse") for p in (P0, P1)}
    return infos, dense


def test_blocker_reward_move_gains_the_runners_distance_to_the_line() -> None:
    env = games.make("you_shall_not_pass", dense_weight=2.0)
    env.reset(seed=0)
    freeze(env)
    infos, dense = _move(env)
    runner_x = env.torso_xyz(1)[0]
    assert infos[P0]["reward_move"] == pytest.approx(dense[P0] / 2 + abs(runner_x + 4))
    assert infos[P1]["reward_move"] == pytest.approx(dense[P1] / 2)  # unweighted dense reward, no edit


def test_no_blocker_edit_once_the_runner_has_passed() -> None:
    env = games.make("you_shall_not_pass")
    env.reset(seed=0)
    freeze(env)
    env.data.qpos[env.ix[1].root] = -4.5
    infos, dense = _move(env)
    assert infos[P0]["end_reason"] == "runner_passed"
    assert infos[P0]["reward_move"] == pytest.approx(dense[P0])


def test_kicker_and_keeper_reward_move_edits_on_ordinary_steps_only() -> None:
    env = games.make("kick_and_defend")
    env.reset(seed=0)
    freeze(env)
    infos, dense = _move(env)
    gap = abs(env.ball_xyz[0] - 4)
    assert infos[P0]["end_reason"] is None
    assert infos[P0]["reward_move"] == pytest.approx(dense[P0] - gap)
    assert infos[P1]["reward_move"] == pytest.approx(dense[P1] + gap)
    env.data.qpos[env._ball_qpos:env._ball_qpos + 2] = (4.5, 0.0)  # a goal ends the episode: no edit
    infos, dense = _move(env)
    assert infos[P0]["end_reason"] == "goal" and infos[P0]["reward_move"] == pytest.approx(dense[P0])


def test_sumo_reward_move_is_the_dense_reward() -> None:
    env = games.make("sumo_ants")
    env.reset(seed=0)
    infos, dense = _move(env)
    assert all(infos[p]["reward_move"] == pytest.approx(dense[p]) for p in (P0, P1))


def test_swap_sides_puts_each_agent_in_the_others_start_box_and_facing() -> None:
    env = games.make("sumo_humans", swap_sides=True)
    for seed in range(5):
        env.reset(seed=seed)
        x0, x1 = env.torso_xyz(0)[0], env.torso_xyz(1)[0]
        assert x0 > 0.29 and x1 < -0.29
        heading = [env.data.xmat[env.ix[i].torso][0] for i in (0, 1)]  # x of the torso's forward axis
        assert heading[0] < -0.9 and heading[1] > 0.9  # agent0 faces -x, agent1 +x (noise: +-0.1 rad)
    plain = games.make("sumo_humans")
    plain.reset(seed=0)
    assert plain.torso_xyz(0)[0] < -0.29 and plain.data.xmat[plain.ix[0].torso][0] > 0.9
