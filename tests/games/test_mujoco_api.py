"""API conformance of every registered MuJoCo game: PettingZoo's checks, spaces, seeding, reward terms."""
from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

import games
from tests.games.test_mujoco_support import MUJOCO_IDS


def test_all_four_games_are_registered() -> None:
    assert MUJOCO_IDS == ["kick_and_defend", "sumo_ants", "sumo_humans", "you_shall_not_pass"]
    assert [gid for gid in MUJOCO_IDS if games.spec(gid).zero_sum] == ["you_shall_not_pass"]


def test_importing_the_package_compiles_nothing() -> None:
    """Listing games must stay cheap: no mujoco import, no scene compilation."""
    code = "import sys, games; games.all_specs(); print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_spaces_and_agents_match_the_spec(game_id: str) -> None:
    s = games.spec(game_id)
    env = games.make(game_id)
    assert env.possible_agents == ["player_0", "player_1"]
    assert env.max_cycles == 500
    obs, infos = env.reset(seed=3)
    for i, p in enumerate(env.possible_agents):
        assert env.observation_space(p).shape == (s.obs_sizes[i],)
        assert env.action_space(p).shape == (s.action_sizes[i],)
        assert obs[p].shape == (s.obs_sizes[i],) and np.all(np.isfinite(obs[p]))
        assert infos[p]["outcome"] is None and infos[p]["end_reason"] is None
    assert env.metadata["name"] == game_id


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_pettingzoo_parallel_api(game_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PettingZoo reports soft API problems as warnings
        parallel_api_test(games.make(game_id), num_cycles=60)


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_pettingzoo_parallel_seed(game_id: str) -> None:
    parallel_seed_test(lambda: games.make(game_id), num_cycles=60)


def _rollout(game_id: str, seed: int, steps: int, **kwargs) -> list[tuple]:
    """``steps`` env steps with seeded random actions, resetting (unseeded) whenever an episode ends."""
    env = games.make(game_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(steps):
        actions = {p: rng.uniform(env.action_space(p).low, env.action_space(p).high) for p in env.agents}
        obs, rew, term, trunc, info = env.step(actions)
        rows.append((obs, rew, term, info))
        if not env.agents:
            obs, _ = env.reset()
    return rows


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_same_seed_same_500_steps(game_id: str) -> None:
    a, b = _rollout(game_id, 7, 500), _rollout(game_id, 7, 500)
    for (oa, ra, ta, ia), (ob, rb, tb, ib) in zip(a, b):
        for p in oa:
            np.testing.assert_array_equal(oa[p], ob[p])
        assert ra == rb and ta == tb and ia == ib
    assert any(r[2]["player_0"] for r in a), "500 random steps should end at least one episode"
    c = _rollout(game_id, 8, 5)
    assert not np.array_equal(a[0][0]["player_0"], c[0][0]["player_0"])


@pytest.mark.parametrize("game_id", MUJOCO_IDS)
def test_reward_is_the_sum_of_its_info_terms(game_id: str) -> None:
    """Gymnasium-style reward-sum check, with default and with non-default weights (terms are weighted)."""
    plain = _rollout(game_id, 11, 150)
    weighted = _rollout(game_id, 11, 150, dense_weight=0.5, sparse_weight=2.0)
    ended = 0
    for (_, r, t, info), (_, rw, _, infow) in zip(plain, weighted):
        for p in r:
            terms, termsw = info[p]["reward_terms"], infow[p]["reward_terms"]
            assert r[p] == pytest.approx(sum(terms.values()), abs=1e-9)
            assert rw[p] == pytest.approx(sum(termsw.values()), abs=1e-9)
            assert {"sparse", "ctrl_cost", "contact_cost", "survive"} <= set(terms)
            assert terms["ctrl_cost"] <= 0 and terms["contact_cost"] <= 0 and abs(terms["survive"]) == 5
            assert termsw["sparse"] == pytest.approx(2.0 * terms["sparse"])
            for k in terms.keys() - {"sparse"}:
                assert termsw[k] == pytest.approx(0.5 * terms[k])
            if t[p]:
                ended += 1
                assert info[p]["outcome"] in ("win", "loss", "tie") and info[p]["end_reason"]
            else:
                assert info[p]["outcome"] is None and terms["sparse"] == 0
    assert ended > 0


def test_step_after_the_end_returns_empty_dicts() -> None:
    env = games.make("sumo_ants", max_cycles=1)
    env.reset(seed=0)
    env.step({p: env.action_space(p).sample() for p in env.agents})
    assert env.agents == []
    assert env.step({}) == ({}, {}, {}, {}, {})


@pytest.mark.parametrize("game_id", ["kick_and_defend", "sumo_humans"])
def test_max_cycles_is_a_parameter(game_id: str) -> None:
    env = games.make(game_id, max_cycles=1500)
    assert env.max_cycles == 1500


def test_observation_layouts() -> None:
    """Spot checks of where the spec's pieces sit in each observation."""
    env = games.make("you_shall_not_pass")
    obs, _ = env.reset(seed=2)
    q = env.data.qpos
    np.testing.assert_array_equal(obs["player_0"][:24], q[env.ix[0].qpos])
    np.testing.assert_array_equal(obs["player_0"][-24:], q[env.ix[1].qpos])
    np.testing.assert_array_equal(obs["player_1"][24:47], env.data.qvel[env.ix[1].qvel])

    env = games.make("kick_and_defend")
    obs, _ = env.reset(seed=2)
    q, o, own = env.data.qpos, obs["player_1"], env.ix[1]
    b = env.ball_xyz
    np.testing.assert_array_equal(o[:22], q[own.root + 2:own.qpos.stop])
    np.testing.assert_allclose(o[-6:], [*(b[:2] - q[own.root:own.root + 2]), b[2], 4 - b[0], 3 - b[1], -3 - b[1]])

    env = games.make("sumo_humans")
    obs, _ = env.reset(seed=2)
    o = obs["player_0"]
    np.testing.assert_array_equal(o[380:382], env.torso_xyz(1)[:2] - env.torso_xyz(0)[:2])
    np.testing.assert_array_equal(o[382:391], env.data.xmat[env.ix[0].torso])
    assert o[391] == env.radius and o[394] == 500
