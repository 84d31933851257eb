"""The port against two SumoAnts episodes recorded under MuJoCo 1.31 (zoo agent v1 in seat 0).

The recording (``shared/reference/gym_compete/trajectories/sumo_ants_agent0_mujoco131.npz``) holds seat 0's
observations, actions and rewards. From an observation the state of seat 0 (qpos, qvel) and the opponent's qpos
can be read back, which is enough for three checks: the observation the port builds from that state, the free
flight that replaying the recorded actions produces (before any contact only seat 0's own state matters), and
the reward of every transition without contact. Contact steps are a known limit: MuJoCo 4's contact solver
differs from 1.31's and no solver setting was found that closes the gap, so nothing here replays them.
"""
from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import games

TRAJECTORIES = (Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" /
                "trajectories" / "sumo_ants_agent0_mujoco131.npz")
QPOS, QVEL, CFRC, OPP_QPOS, REL_XY, XMAT, ARENA = (slice(0, 15), slice(15, 29), slice(29, 107), slice(107, 122),
                                                    slice(122, 124), slice(124, 133), slice(133, 137))
"""Blocks of the 137-long ant observation (MUJOCO_GAMES.md)."""


def episodes() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(observations [T, 137], actions [T, 8], rewards [T]) of each recorded episode; skip when absent."""
    if not TRAJECTORIES.is_file():
        pytest.skip(f"recorded trajectory {TRAJECTORIES} not available")
    with np.load(TRAJECTORIES, allow_pickle=False) as data:
        return [(data[f"observations_ep{k}"], data[f"actions_ep{k}"], data[f"rewards_ep{k}"]) for k in (0, 1)]


def first_contact(obs: np.ndarray) -> int:
    """Index of the first observation with a non-zero (external force) cfrc_ext: the agent touched something."""
    touching = np.abs(obs[:, CFRC]).max(axis=1) > 0
    return int(np.argmax(touching))


def load_state(env, ob: np.ndarray) -> None:
    """Seat 0's qpos and qvel, the opponent's qpos (its qvel is not observed: zero), the arena radius and the
    step count, written into ``env`` from one recorded observation; kinematics recomputed."""
    m, d = env.model, env.data
    env.radius = float(ob[ARENA][0])
    m.geom_size[env._arena, 0] = env.radius
    d.qvel[:] = 0.0
    d.qpos[env.ix[0].qpos], d.qvel[env.ix[0].qvel], d.qpos[env.ix[1].qpos] = ob[QPOS], ob[QVEL], ob[OPP_QPOS]
    env._t = int(round(env.max_cycles - ob[ARENA][3]))
    mujoco.mj_forward(m, d)
    mujoco.mj_rnePostConstraint(m, d)


def test_a_observation_rebuilt_from_the_recorded_state_matches() -> None:
    """Every block but the contact forces is a function of the recorded state: positions, velocities, relative
    xy and the arena values match to float precision; the torso orientation (computed by the port's kinematics
    from the quaternion) to 2e-3 at worst (1.31 and 4 leave ``xmat`` at slightly different RK4 stages during
    fast spins) and 1e-5 in the median; contact forces match where the recording has none (free flight)."""
    env = games.make("sumo_ants")
    env.reset(seed=0)
    for obs, _, _ in episodes():
        rebuilt = []
        for ob in obs:
            load_state(env, ob)
            rebuilt.append(env._observe()["player_0"])
        rebuilt = np.array(rebuilt)
        for block in (QPOS, QVEL, OPP_QPOS, REL_XY, ARENA):
            np.testing.assert_allclose(rebuilt[:, block], obs[:, block], atol=1e-6, rtol=0)
        err = np.abs(rebuilt[:, XMAT] - obs[:, XMAT])
        assert err.max() < 2e-3 and np.median(err) < 1e-5
        free = first_contact(obs)
        assert free > 20
        assert np.abs(rebuilt[:free, CFRC]).max() == 0.0


def replay_free_flight(physics: str, obs: np.ndarray, actions: np.ndarray) -> float:
    """Largest |qpos error| of seat 0 when the recorded actions are replayed from the recorded first state,
    over the steps before the recording's first contact."""
    env = games.make("sumo_ants", physics=physics)
    env.reset(seed=0)
    load_state(env, obs[0])
    ix0, ix1 = env.ix
    worst = 0.0
    for t in range(first_contact(obs) - 1):
        env.data.ctrl[ix0.ctrl], env.data.ctrl[ix1.ctrl] = actions[t], 0.0
        env._advance()
        worst = max(worst, float(np.abs(env.data.qpos[ix0.qpos] - obs[t + 1, QPOS]).max()))
    env.close()
    return worst


def test_c_free_flight_replays_to_1e_3_under_the_default_physics() -> None:
    """About 35 env steps of falling with the legs moving: MuJoCo 1.31's masses reproduce them to 1e-3 (the
    masses are all that differs in flight); current MuJoCo's masses are clearly further off."""
    for obs, actions, _ in episodes():
        default = replay_free_flight("mujoco131", obs, actions)
        current = replay_free_flight("mujoco4", obs, actions)
        assert default < 1e-3
        assert current > 2 * default


def test_d_recorded_rewards_match_the_ports_reward_without_contact() -> None:
    """The recorded reward of a transition whose next state has no contact equals the port's: -|xy| - 0.1 *
    sum(a^2) on the raw (unclipped) action + 5 (the recording is float32). Several recorded actions leave
    [-1, 1], so a clipped control cost would fail here."""
    env = games.make("sumo_ants")
    env.reset(seed=0)
    checked = outside = 0
    for obs, actions, rewards in episodes():
        for t in range(first_contact(obs) - 1):
            load_state(env, obs[t + 1])
            env.rules.refresh()
            env.data.ctrl[env.ix[0].ctrl] = actions[t]
            terms = {k: v.item() for k, v in env.rules.dense((None, None))[0].items()}
            assert terms["contact_cost"] == 0.0
            assert sum(terms.values()) == pytest.approx(float(rewards[t]), abs=1e-4)
            checked += 1
            clipped = np.clip(actions[t], -1, 1)
            if np.abs(actions[t]).max() > 1:  # a clipped cost would miss these by more than the precision
                outside += 1
                assert abs(-0.1 * float(clipped @ clipped) - terms["ctrl_cost"]) > 1e-3
    assert checked > 60 and outside >= 8
