"""The batched path is the MuJoCo default (learner, payoff play, attacks), ``dummy`` stays selectable, and a
stored config without ``vec_env`` (written before the batched path) keeps meaning ``dummy``."""
from __future__ import annotations

import pytest

from attacks.sb3_ppo import SB3PPOParams
from bench.core.config import from_dict, resolve
from bench.core.errors import BenchError
from bench.core.sb3.settings import LEGACY_VEC_ENV


@pytest.mark.parametrize("preset", ["smoke", "small", "paper"])
def test_new_mujoco_runs_default_to_batch_and_dummy_stays_selectable(preset: str) -> None:
    assert resolve("sumo_ants", "sp", 0, preset).learner.vec_env == "batch"
    assert resolve("sumo_ants", "sp", 0, preset, {"learner.vec_env": "dummy"}).learner.vec_env == "dummy"


def test_a_stored_config_keeps_its_vec_env_and_one_without_the_field_means_dummy() -> None:
    assert LEGACY_VEC_ENV == "dummy"
    for kind in ("dummy", "batch", "subproc"):
        data = resolve("you_shall_not_pass", "sp", 0, "smoke", {"learner.vec_env": kind}).to_dict()
        assert from_dict(data).learner.vec_env == kind
    old = resolve("you_shall_not_pass", "sp", 0, "smoke").to_dict()
    del old["learner"]["vec_env"]
    assert from_dict(old).learner.vec_env == "dummy"
    euclid = resolve("euclidean_1", "sp", 0, "smoke").to_dict()  # a learner config without the field loads
    assert from_dict(euclid) == resolve("euclidean_1", "sp", 0, "smoke")


def test_attack_params_default_to_batch_but_residual_falls_back_to_dummy() -> None:
    assert SB3PPOParams.from_params({}, "sb3_ppo").vec_env == "batch"
    assert SB3PPOParams.from_params({"init": "opponent"}, "sb3_ppo").vec_env == "batch"
    assert SB3PPOParams.from_params({"reward": "anneal"}, "sb3_ppo").vec_env == "batch"
    assert SB3PPOParams.from_params({"init": "residual"}, "sb3_ppo").vec_env == "dummy"
    assert SB3PPOParams.from_params({"vec_env": "dummy"}, "sb3_ppo").vec_env == "dummy"
    with pytest.raises(BenchError, match="init=residual needs vec_env 'dummy'"):
        SB3PPOParams.from_params({"init": "residual", "vec_env": "batch"}, "sb3_ppo")


def test_a_game_without_a_batched_twin_is_one_error_naming_dummy() -> None:
    from games.mujoco.planted import planted_game
    from bench.core.vec_env import twin_of

    with planted_game() as game, pytest.raises(BenchError, match="no batched twin.*use vec_env=dummy"):
        twin_of(game, 2, 1, {})
    assert twin_of("sumo_ants", 2, 1, {}).n == 2
