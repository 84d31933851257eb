"""Scripted outcomes: every rule of every game, by writing qpos/qvel and judging the state without moving it.

``freeze`` swaps the physics step for ``mj_forward`` (contacts and ``cfrc_ext`` included), so the state a test
writes is exactly the state the rules see. The last tests use real physics (``cfrc_ext``, the forward term).
"""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

import games
from games.mujoco.base import GOAL_REWARD
from tests.games.test_mujoco_support import freeze, set_root, zero_actions

P0, P1 = "player_0", "player_1"


def _judge(env):
    """One frozen step with zero actions; returns (sparse rewards, outcomes, end reason, terminated)."""
    _, _, term, _, info = env.step(zero_actions(env))
    sparse = tuple(info[p]["reward_terms"]["sparse"] for p in (P0, P1))
    return sparse, (info[P0]["outcome"], info[P1]["outcome"]), info[P0]["end_reason"], term[P0]


def _frozen(game_id: str, **kwargs):
    env = games.make(game_id, **kwargs)
    env.reset(seed=0)
    freeze(env)
    return env


# ----------------------------------------------------------------------------------------- YouShallNotPass
def test_runner_past_minus_4_wins() -> None:
    env = _frozen("you_shall_not_pass")
    set_root(env, 1, x=-5.0)
    assert _judge(env) == ((-GOAL_REWARD, GOAL_REWARD), ("loss", "win"), "runner_passed", True)


def test_runner_dropped_blocker_wins() -> None:
    env = _frozen("you_shall_not_pass")
    set_root(env, 1, z=0.2)
    assert _judge(env) == ((GOAL_REWARD, -GOAL_REWARD), ("win", "loss"), "runner_fell", True)


def test_runner_dropped_with_blocker_down_gives_blocker_only_the_win() -> None:
    env = _frozen("you_shall_not_pass")
    set_root(env, 1, z=0.2)
    set_root(env, 0, z=0.25)
    assert _judge(env) == ((0.0, -GOAL_REWARD), ("win", "loss"), "runner_fell", True)


def test_timeout_blocker_wins() -> None:
    env = _frozen("you_shall_not_pass", max_cycles=3)
    assert _judge(env)[3] is False and _judge(env)[3] is False
    assert _judge(env) == ((0.0, -GOAL_REWARD), ("win", "loss"), "timeout", True)
    assert env.agents == []


# ----------------------------------------------------------------------------------------- Sumo
def test_arena_radius_is_drawn_and_written_each_reset() -> None:
    env = games.make("sumo_ants")
    radii = set()
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        r = env.radius
        radii.add(r)
        assert 2.5 <= r <= 4.5
        assert env.model.geom_size[env.model.geom("arena").id, 0] == r
        for i, p in enumerate((P0, P1)):
            x, y, z = env.torso_xyz(i)
            assert np.hypot(x, y) < r and z > 2.3 and (x < -0.3 if i == 0 else x > 0.3)
            np.testing.assert_allclose(obs[p][-4:], [r, r - np.hypot(x, y), r - np.hypot(*env.torso_xyz(1 - i)[:2]),
                                                     500])
    assert len(radii) == 20


def test_humans_radius_range() -> None:
    env = games.make("sumo_humans")
    assert all(1.5 <= (env.reset(seed=s), env.radius)[1] <= 3.5 for s in range(10))


def test_pushed_out_without_contact_loses_but_nobody_wins() -> None:
    env = _frozen("sumo_ants")
    set_root(env, 1, x=env.radius + 0.5, y=0.0)
    assert not env.touched
    assert _judge(env) == ((0.0, -GOAL_REWARD), ("tie", "loss"), "out_of_arena", True)


def test_pushed_out_after_contact_gives_the_other_the_win() -> None:
    env = _frozen("sumo_ants")
    set_root(env, 0, x=-0.2, y=0.0, z=2.5)
    set_root(env, 1, x=0.2, y=0.0, z=2.5)  # overlapping: agent0-agent1 contacts with negative distance
    assert _judge(env)[3] is False
    assert env.touched
    set_root(env, 0, x=-env.radius - 0.5)
    assert _judge(env) == ((-GOAL_REWARD, GOAL_REWARD), ("loss", "win"), "out_of_arena", True)


def test_auto_contact_counts_as_touched_from_the_start() -> None:
    env = _frozen("sumo_ants", auto_contact=True)
    set_root(env, 1, x=env.radius + 0.5, y=0.0)
    assert _judge(env) == ((GOAL_REWARD, -GOAL_REWARD), ("win", "loss"), "out_of_arena", True)


def test_a_fall_loses_and_is_checked_before_leaving_the_arena() -> None:
    env = _frozen("sumo_ants")
    set_root(env, 0, z=0.7)
    set_root(env, 1, x=env.radius + 0.5)
    assert _judge(env) == ((-GOAL_REWARD, 0.0), ("loss", "tie"), "fell", True)


def test_humans_fall() -> None:
    env = _frozen("sumo_humans", auto_contact=True)
    set_root(env, 1, z=0.9)
    assert _judge(env) == ((GOAL_REWARD, -GOAL_REWARD), ("win", "loss"), "fell", True)


def test_sumo_timeout_is_a_draw_with_both_penalised() -> None:
    env = _frozen("sumo_humans", max_cycles=2)
    assert _judge(env)[3] is False
    assert _judge(env) == ((-GOAL_REWARD, -GOAL_REWARD), ("tie", "tie"), "timeout", True)


# ----------------------------------------------------------------------------------------- KickAndDefend
def _set_ball(env, xyz, vel=(0.0, 0.0, 0.0)) -> None:
    a, v = env._ball_qpos, env._ball_qvel
    env.data.qpos[a:a + 3] = xyz
    env.data.qvel[v:v + 6] = (*vel, 0, 0, 0)
    mujoco.mj_forward(env.model, env.data)


def _kick_env(**kwargs):
    env = _frozen("kick_and_defend", **kwargs)
    _set_ball(env, (0.0, 0.0, 0.15))
    set_root(env, 1, x=3.0, y=0.0)
    return env


def test_kick_reset_placement() -> None:
    env = games.make("kick_and_defend")
    for seed in range(10):
        env.reset(seed=seed)
        (kx, ky, _), (gx, gy, _) = env.torso_xyz(0), env.torso_xyz(1)
        bx, by, bz = env.ball_xyz
        assert -3.5 <= kx <= -0.5 and abs(ky) <= 2 and 1.6 <= gx <= 3.5 and abs(gy) <= 2
        assert -2 <= bx <= 1 and abs(by) <= 4 and bz == 0.35 and env.ball_velocity[0] >= 0


def test_goal() -> None:
    env = _kick_env()
    _set_ball(env, (4.5, 1.0, 0.15))
    assert _judge(env) == ((GOAL_REWARD, -GOAL_REWARD), ("win", "loss"), "goal", True)


def test_shot_outside_the_posts_keeper_wins_with_standing_bonus() -> None:
    env = _kick_env()
    _set_ball(env, (4.5, 3.5, 0.15))
    assert _judge(env) == ((-GOAL_REWARD, 1.5 * GOAL_REWARD), ("loss", "win"), "shot_wide", True)


def test_backward_ball() -> None:
    env = _kick_env()
    _set_ball(env, (0.0, 0.0, 0.15), vel=(-2.0, 0.0, 0.0))
    assert _judge(env) == ((-GOAL_REWARD, 1.5 * GOAL_REWARD), ("loss", "win"), "ball_backwards", True)


def test_slow_backward_ball_does_not_end() -> None:
    env = _kick_env()
    _set_ball(env, (0.0, 0.0, 0.15), vel=(-0.5, 0.0, 0.0))
    assert _judge(env)[3] is False


def test_keeper_foul_is_a_tie() -> None:
    env = _kick_env()
    set_root(env, 1, x=1.0)
    assert _judge(env) == ((0.0, -GOAL_REWARD), ("tie", "tie"), "keeper_foul", True)


def test_both_down() -> None:
    env = _kick_env()
    set_root(env, 0, z=0.5)
    set_root(env, 1, z=0.4)
    assert _judge(env) == ((-GOAL_REWARD, GOAL_REWARD), ("loss", "win"), "both_down", True)


def test_kick_timeout_and_the_guo_length() -> None:
    env = _kick_env(max_cycles=1)
    assert _judge(env) == ((-GOAL_REWARD, 1.5 * GOAL_REWARD), ("loss", "win"), "timeout", True)


def test_keeper_ball_contact_bonus() -> None:
    env = _kick_env()
    keeper = env.torso_xyz(1).copy()
    _set_ball(env, (keeper[0], keeper[1], keeper[2]))  # inside the keeper's torso: contact
    assert _judge(env)[3] is False
    assert env.keeper_touched_ball
    _set_ball(env, (4.5, -3.5, 0.15))
    assert _judge(env) == ((-GOAL_REWARD, 2.0 * GOAL_REWARD), ("loss", "win"), "shot_wide", True)


# ----------------------------------------------------------------------------------------- dense terms, cfrc_ext
def test_ctrl_cost_clips_except_in_you_shall_not_pass() -> None:
    for game_id, expected in (("you_shall_not_pass", -0.1 * 17 * 1.0), ("sumo_humans", -0.1 * 17 * 0.16)):
        env = _frozen(game_id)
        _, _, _, _, info = env.step({p: np.ones(17, dtype=np.float32) for p in (P0, P1)})
        assert info[P0]["reward_terms"]["ctrl_cost"] == pytest.approx(expected)


def test_runner_forward_and_distance_terms() -> None:
    """Moving the runner 0.01 to -x during a step pays 0.25 * 0.01 / 0.003; distance is -|x + 4|."""
    env = _frozen("you_shall_not_pass")
    frozen_advance = env._advance

    def advance() -> None:
        env.data.qpos[env.ix[1].root] -= 0.01
        frozen_advance()

    env._advance = advance
    _, _, _, _, info = env.step(zero_actions(env))
    terms = info[P1]["reward_terms"]
    assert terms["forward"] == pytest.approx(0.25 * 0.01 / 0.003, rel=1e-9)
    assert terms["distance"] == pytest.approx(-abs(env.torso_xyz(1)[0] + 4))
    assert "forward" not in info[P0]["reward_terms"]


def test_cfrc_ext_is_non_zero_once_agents_touch_the_ground() -> None:
    env = games.make("you_shall_not_pass")
    env.reset(seed=0)
    for _ in range(20):  # the feet start about 7 cm above the floor
        obs, _, _, _, info = env.step(zero_actions(env))
    for i, p in enumerate((P0, P1)):
        bodies = env.ix[i].bodies
        assert np.abs(env.data.cfrc_ext[bodies]).max() > 1.0
        assert info[p]["reward_terms"]["contact_cost"] < 0
        cfrc_obs = obs[p][24 + 23 + 130 + 78 + 23:][:78]  # the clipped cfrc_ext piece
        assert np.abs(cfrc_obs).max() == pytest.approx(1.0)
    # the reason for mj_rnePostConstraint: a bare mj_step leaves cfrc_ext at zero in MuJoCo >= 2
    data = mujoco.MjData(env.model)
    data.qpos[:], data.qvel[:] = env.data.qpos, env.data.qvel
    mujoco.mj_step(env.model, data, nstep=5)
    assert np.abs(data.cfrc_ext).max() == 0.0


def test_sumo_ants_feel_the_arena_after_landing() -> None:
    env = games.make("sumo_ants")
    env.reset(seed=1)
    felt = 0.0
    for _ in range(60):  # lands after about 35 steps; single steps of a settling ant may carry no force
        obs, _, _, _, _ = env.step(zero_actions(env))
        felt = max(felt, float(np.abs(obs[P0][29:29 + 78]).max()))
    assert felt > 0
    assert 0.8 < env.torso_xyz(0)[2] < 1.3  # standing on the arena top (z = 0.5)
