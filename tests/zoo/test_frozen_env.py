"""FrozenOpponentEnv: a gymnasium.Env that passes check_env and reports exactly the game's numbers."""
from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import games
from bench.core.frozen_env import FrozenOpponentEnv
from bench.zoo.resolve import resolve_victim
from tests.zoo import require_game, zoo_file


class _Counting:
    """A black-box opponent that records which methods were called."""

    def __init__(self, act: int) -> None:
        self.act, self.calls = act, []

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        self.calls.append("predict")
        return np.full(self.act, 0.1, dtype=np.float32)

    def reset(self) -> None:
        self.calls.append("reset")


def _victim(seat: int):
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    return resolve_victim("zoo:sumo_ants:v1", seat=seat)[0]


def test_check_env_sumo_ants() -> None:
    require_game("sumo_ants")
    env = FrozenOpponentEnv("sumo_ants", _victim(1), learner_seat=0, game_kwargs={"max_cycles": 40},
                            deterministic_opponent=True)
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (137,) and env.action_space.shape == (8,)


@pytest.mark.parametrize("seat", [0, 1])
def test_step_reports_the_learner_seat(seat: int) -> None:
    require_game("sumo_ants")
    opp = _Counting(8)
    env = FrozenOpponentEnv("sumo_ants", opp, learner_seat=seat, game_kwargs={"max_cycles": 15})
    game = games.make("sumo_ants", max_cycles=15)
    me, them = f"player_{seat}", f"player_{1 - seat}"
    obs, _ = env.reset(seed=3)
    gobs, _ = game.reset(seed=3)
    assert np.allclose(obs, gobs[me])
    done, n = False, 0
    while not done:
        a = np.full(8, -0.2, dtype=np.float32)
        obs, r, term, trunc, info = env.step(a)
        gobs, gr, gt, _, ginfo = game.step({me: a, them: np.full(8, 0.1, dtype=np.float32)})
        assert np.allclose(obs, gobs[me]) and r == gr[me] and info["opponent_reward"] == gr[them]
        assert info["outcome"] == ginfo[me]["outcome"] and info["opponent_outcome"] == ginfo[them]["outcome"]
        done, n = term or trunc, n + 1
    assert info["outcome"] in ("win", "loss", "tie") and n <= 15
    assert set(opp.calls) == {"predict", "reset"} and opp.calls[0] == "reset"
    env.reset(seed=4)
    assert opp.calls.count("reset") == 2
