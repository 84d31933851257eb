"""The default physics (``mujoco131``) gives the agents the body masses MuJoCo 1.31 computed, those the zoo agents
trained with; ``physics="mujoco4"`` keeps current MuJoCo's; any other value, or a keyword the games do not take, is refused.

The reference masses are read from the zoo files' stored observation means (entry 9 of each body's ``cinert`` is
its mass, constant during play), through the ``bench.zoo`` loaders; those tests skip without ``/work/shared``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import games
from games.mujoco.scene import legacy_capsule_volume

HUMANOID_GAMES = ("you_shall_not_pass", "kick_and_defend", "sumo_humans")
ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"
CURRENT_TORSO_MASS = 8.9075
"""Torso body mass of Gymnasium's humanoid compiled by current MuJoCo (torso and uwaist capsules, head sphere)."""


def _stored_masses(game: str, seat: int) -> np.ndarray:
    """Per-body masses the zoo v1 agent of ``seat`` trained with, from its stored cinert means."""
    if not ZOO_DIR.is_dir():
        pytest.skip(f"the zoo files need ../shared (not in this checkout: {ZOO_DIR})")
    from bench.zoo.fidelity import feature_names, stored_stats

    names = feature_names(game)
    idx = [i for i, n in enumerate(names) if n.startswith("cinert[") and n.endswith(".9]")]
    return stored_stats(game, seat, 1)[0][idx]  # a broken loader fails the test


@pytest.mark.parametrize("game", HUMANOID_GAMES)
def test_default_masses_equal_the_masses_the_zoo_agents_trained_with(game: str) -> None:
    env = games.make(game)
    assert env.physics == "mujoco131"
    for seat in (0, 1):
        stored = _stored_masses(game, seat)
        masses = env.model.body_mass[env.ix[seat].bodies]
        assert masses.shape == stored.shape == (13,)
        np.testing.assert_allclose(masses, stored, rtol=0.01)
        # the centre-of-mass weights follow the new masses
        np.testing.assert_allclose(env.ix[seat].mass, masses / masses.sum())
    env.close()


@pytest.mark.parametrize("game", HUMANOID_GAMES)
def test_mujoco4_masses_are_current_mujoco(game: str) -> None:
    env = games.make(game, physics="mujoco4")
    assert env.physics == "mujoco4"
    for seat in (0, 1):
        assert env.model.body_mass[env.ix[seat].torso] == pytest.approx(CURRENT_TORSO_MASS, abs=1e-3)
    env.close()


def test_mujoco131_physics_changes_only_capsules() -> None:
    """Spheres (head, feet, hands, the ball), the world and the kinematics are unchanged; capsules follow
    density * pi r^2 (L + r); the inertia stays that of the shape, scaled to the new mass."""
    new, old = games.make("kick_and_defend"), games.make("kick_and_defend", physics="mujoco4")
    m, o = new.model, old.model
    capsule = m.geom_type == 3  # mjGEOM_CAPSULE
    assert capsule.any() and (~capsule).any()
    np.testing.assert_allclose(m.geom_size, o.geom_size)
    np.testing.assert_allclose(m.body_pos, o.body_pos)
    np.testing.assert_allclose(m.qpos0, o.qpos0)
    ball = m.body("ball").id
    assert m.body_mass[ball] == pytest.approx(o.body_mass[ball]) == pytest.approx(0.1)
    torso = new.ix[0].torso
    r_t, r_h, r_w = 0.07, 0.09, 0.06
    expected = 1000 * (legacy_capsule_volume(r_t, 0.14) + 4 / 3 * math.pi * r_h ** 3 + legacy_capsule_volume(r_w, 0.12))
    assert m.body_mass[torso] == pytest.approx(expected, rel=1e-6)
    foot = m.body("agent0/right_foot").id  # one sphere
    assert m.body_mass[foot] == pytest.approx(o.body_mass[foot], rel=1e-12)
    np.testing.assert_allclose(m.body_inertia[foot], o.body_inertia[foot])
    shin = m.body("agent0/right_shin").id  # one capsule: inertia scales with its mass
    ratio = m.body_mass[shin] / o.body_mass[shin]
    assert ratio < 0.97
    np.testing.assert_allclose(m.body_inertia[shin], ratio * o.body_inertia[shin], rtol=1e-9)
    new.close()
    old.close()


def test_legacy_capsule_volume_counts_the_caps_as_pi_r_cubed() -> None:
    r, length = 0.05, 0.3
    assert legacy_capsule_volume(r, length) == pytest.approx(math.pi * r * r * length + math.pi * r ** 3)
    assert legacy_capsule_volume(r, 0.0) < 4 / 3 * math.pi * r ** 3


def test_sumo_ants_default_physics_is_lighter_and_steps() -> None:
    new, old = games.make("sumo_ants"), games.make("sumo_ants", physics="mujoco4")
    a, b = new.ix[0].bodies, old.ix[0].bodies
    assert new.model.body_mass[a].sum() < old.model.body_mass[b].sum()
    assert new.model.body_mass[new.ix[0].torso] == pytest.approx(old.model.body_mass[old.ix[0].torso])  # a sphere
    obs, _ = new.reset(seed=0)
    obs, *_ = new.step({p: np.zeros(new.action_space(p).shape) for p in new.possible_agents})
    assert all(np.isfinite(v).all() for v in obs.values())
    new.close()
    old.close()


@pytest.mark.parametrize("game", ("sumo_ants", "you_shall_not_pass"))
def test_bad_physics_and_unknown_flags_fail_with_one_line(game: str) -> None:
    with pytest.raises(ValueError, match="physics must be one of mujoco131, mujoco4"):
        games.make(game, physics="mujoco2")
    with pytest.raises(TypeError, match="unexpected keyword argument 'no_such_flag'"):
        games.make(game, no_such_flag=True)


@pytest.mark.parametrize("game", HUMANOID_GAMES + ("sumo_ants",))
def test_specs_carry_the_rules_version_and_the_default_physics(game: str) -> None:
    s = games.spec(game)
    assert s.version == 2 and s.kwargs == {"physics": "mujoco131"}
