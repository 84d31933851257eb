"""Which physics a policy was trained under is recorded in its file and checked where it meets a game.

Zoo files and SB3 learner files record ``physics`` and ``game_version``; a policy played in a game built with
the other physics gets a ``PhysicsMismatchWarning`` (one function, called by the frozen-opponent wrapper and by
the learner's evaluation); zoo victims are attacked in the games' default physics, their own.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import games
from bench.core.frozen_env import FrozenOpponentEnv, PhysicsMismatchWarning, warn_on_physics_mismatch
from bench.core.policy import load_policy
from bench.core.sb3.files import physics_of
from bench.core.sb3.learner import SB3Learner
from bench.core.sb3.settings import SB3Config
from bench.zoo.files import import_zoo_file
from bench.zoo.resolve import resolve_victim
from tests.zoo import zoo_file


def _zoo_ant():
    zoo_file("sumo__ants__agent_parameters-v1.npy")
    return resolve_victim("zoo:sumo_ants:v1", seat=1)[0]


def test_zoo_victims_play_the_default_physics_without_a_warning() -> None:
    from bench.core.store import default_root
    from bench.jobs.targets import victim_ref

    victim = _zoo_ant()
    assert victim.physics == "mujoco131"
    ref = victim_ref(None, "zoo:sumo_ants:v1", 1, root=default_root())
    assert ref.game == "sumo_ants" and ref.game_kwargs == {}
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhysicsMismatchWarning)
        FrozenOpponentEnv("sumo_ants", victim, learner_seat=0).close()


def test_a_zoo_victim_in_current_masses_is_warned_about() -> None:
    with pytest.warns(PhysicsMismatchWarning, match="trained under physics 'mujoco131'.*sumo_ants.*'mujoco4'"):
        FrozenOpponentEnv("sumo_ants", _zoo_ant(), learner_seat=0, game_kwargs={"physics": "mujoco4"}).close()


def test_policies_without_a_physics_and_non_mujoco_games_are_not_judged() -> None:
    class Plain:
        def predict(self, obs, deterministic=True):
            return obs

        def reset(self):
            return None

    assert not warn_on_physics_mismatch(Plain(), games.make("sumo_ants"))
    assert not warn_on_physics_mismatch(_zoo_ant(), games.make("euclidean_1"))


def test_imported_zoo_files_record_physics_and_rules_version(tmp_path: Path) -> None:
    stem = import_zoo_file(zoo_file("sumo__ants__agent_parameters-v1.npy"), tmp_path)
    meta = json.loads(stem.with_suffix(".json").read_text())
    assert meta["physics"] == "mujoco131" and meta["game_version"] == games.spec("sumo_ants").version == 2
    assert load_policy(stem).physics == "mujoco131"


def test_sb3_files_record_the_learners_physics_and_warn_when_played_elsewhere(tmp_path: Path) -> None:
    cfg = SB3Config(n_envs=1, n_steps=16, n_minibatches=2)
    learner = SB3Learner("sumo_ants", {"physics": "mujoco4", "max_cycles": 5}, cfg)
    policy = learner.new_policy(0, seed=0)
    assert policy.physics == "mujoco4" and policy.with_weights(policy.weights).physics == "mujoco4"
    learner.save(policy, tmp_path / "p", {"game": "sumo_ants"})
    meta = json.loads((tmp_path / "p.json").read_text())
    assert meta["physics"] == "mujoco4" and meta["game_version"] == 2
    loaded = load_policy(tmp_path / "p")
    assert loaded.physics == "mujoco4"
    default = SB3Learner("sumo_ants", {"max_cycles": 5}, cfg)
    with pytest.warns(PhysicsMismatchWarning, match="player_0 policy trained under physics 'mujoco4'"):
        result = default.play(loaded, default.new_policy(1, seed=1), episodes=1, seed=0)
    assert np.isfinite(result.returns).all()


def test_files_from_before_the_physics_entry_are_read_as_their_then_default() -> None:
    assert physics_of({"physics": "mujoco131"}) == "mujoco131"
    assert physics_of({}) == "mujoco4"
