"""Fidelity: the scenes built in code agree with the original gym_compete scenes compiled under MuJoCo 4.

Everything compared here agrees within 1e-6 (in fact exactly), and 40 env steps of the same state and controls
give bitwise-identical trajectories. The differences that remain, and why they do not matter:

* Unnamed bodies: the original files name the ant's lower-leg bodies ``agentN/anon<random digits>`` (names made
  up by the original scene generator); Gymnasium's ``ant.xml`` leaves them unnamed, so ours are ``""``. Compared:
  every other body name, and that the unnamed ones sit at the same places.
* ``agentN/wind`` (SumoHumans only): a zero-mass, non-colliding (contype 0, conaffinity 0) marker geom on each
  torso in the original; it has no effect on physics and is left out, so SumoHumans has 38 geoms, not 40.
* Arena radius (SumoHumans): compiled at 3.5, the largest radius its resets draw (the spec: "compile with the
  largest R"), where the original file says 4.5; every reset overwrites it anyway (the geom size, and with it
  rbound/aabb, are the only values that differ).
* Ant root joint range: the original writes ``range="-30 30"`` on the ant's free joint; free joints are never
  limited, so MuJoCo ignores it. Ranges are compared on limited joints only.
* Arena ``conaffinity``: the original's ``0xffffffff`` is not parsed by MuJoCo 4; both sides use -1 (all bits).
* Masses: the games' default physics (``mujoco131``) gives the capsules MuJoCo 1.31's masses, so the comparison
  with the originals compiled under MuJoCo 4 is made with ``physics="mujoco4"`` (``test_mujoco_physics`` checks
  the 1.31 masses against those the zoo agents trained with).
* ``disableflags``: the games disable MuJoCo's auto-reset (a blow-up ends the episode with ``end_reason``
  ``non_finite`` instead of teleporting the agents to their initial pose); that bit is masked in the comparison.
* Cosmetic only: colours, materials, textures, cameras (ours: one overview camera plus Gymnasium's arm camera) and
  the ``<visual>`` block are not compared.
"""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

import games
from tests.games.test_mujoco_support import MUJOCO_IDS, reference_model

TOL = 1e-6
BODY_FIELDS = ("body_pos", "body_quat", "body_ipos", "body_iquat", "body_mass", "body_inertia", "body_parentid")
JOINT_FIELDS = ("jnt_type", "jnt_axis", "jnt_pos", "jnt_stiffness", "jnt_limited", "jnt_margin", "dof_damping",
                "dof_armature", "dof_frictionloss", "qpos0")
ACTUATOR_FIELDS = ("actuator_gear", "actuator_ctrlrange", "actuator_ctrllimited", "actuator_trnid",
                   "actuator_gainprm", "actuator_biasprm")
GEOM_FIELDS = ("geom_size", "geom_pos", "geom_quat", "geom_type", "geom_bodyid", "geom_friction", "geom_condim",
               "geom_margin", "geom_contype", "geom_conaffinity", "geom_solref", "geom_solimp", "geom_gap")
OPTION_FIELDS = ("timestep", "integrator", "solver", "iterations", "tolerance", "ls_iterations", "ls_tolerance",
                 "noslip_iterations", "cone", "jacobian", "impratio", "density", "viscosity", "disableflags",
                 "enableflags", "o_margin", "gravity", "wind", "magnetic", "o_solref", "o_solimp", "o_friction")
COSMETIC_OR_LISTED = {"agent0/wind", "agent1/wind", "arena"}


@pytest.fixture(scope="module", params=MUJOCO_IDS)
def pair(request) -> tuple[str, mujoco.MjModel, mujoco.MjModel]:
    return request.param, games.make(request.param, physics="mujoco4").model, reference_model(request.param)


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    if a.size:
        assert np.abs(a - b).max() <= TOL, f"{what}: max difference {np.abs(a - b).max()}"


def test_sizes(pair) -> None:
    _, m, r = pair
    for n in ("nq", "nv", "nu", "nbody", "njnt", "ntendon", "nwrap"):
        assert getattr(m, n) == getattr(r, n), n


def test_body_names_after_prefixing(pair) -> None:
    _, m, r = pair
    for i in range(r.nbody):
        ours, theirs = m.body(i).name, r.body(i).name
        if theirs.split("/")[-1].startswith("anon"):
            assert ours == "" and theirs.startswith(m.body(m.body_rootid[i]).name.split("/")[0])
        else:
            assert ours == theirs


def test_bodies_joints_actuators_tendons(pair) -> None:
    """Masses, inertias, initial positions and orientations, joints, actuator ranges and gears, tendons."""
    _, m, r = pair
    for f in BODY_FIELDS + JOINT_FIELDS + ACTUATOR_FIELDS + ("tendon_range", "wrap_prm", "wrap_objid"):
        _close(getattr(m, f), getattr(r, f), f)
    limited = r.jnt_limited.astype(bool)
    _close(m.jnt_range[limited], r.jnt_range[limited], "jnt_range (limited joints)")
    np.testing.assert_array_equal(m.jnt_limited, r.jnt_limited)


def test_geoms_by_name(pair) -> None:
    """Sizes (and contact parameters) of every agent geom, the floor, goal lines, ball and goal box."""
    _, m, r = pair
    ours = {m.geom(i).name: i for i in range(m.ngeom)}
    theirs = {r.geom(i).name: i for i in range(r.ngeom)}
    assert set(theirs) - set(ours) <= COSMETIC_OR_LISTED and set(ours) <= set(theirs)
    for name in sorted(set(ours) & set(theirs) - COSMETIC_OR_LISTED):
        for f in GEOM_FIELDS:
            _close(getattr(m, f)[ours[name]], getattr(r, f)[theirs[name]], f"{f}[{name}]")


def test_arena(pair) -> None:
    game_id, m, r = pair
    if game_id.startswith("sumo"):
        a, b = m.geom("arena"), r.geom("arena")
        _close(a.size[1:], b.size[1:], "arena half-height")
        _close(a.pos, b.pos, "arena pos")
        _close(a.friction, b.friction, "arena friction")
        assert a.size[0] == (3.5 if game_id == "sumo_humans" else 4.5)
        assert a.contype == b.contype and a.conaffinity == b.conaffinity


def test_physics_options(pair) -> None:
    _, m, r = pair
    autoreset = int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    assert m.opt.disableflags & autoreset
    for f in OPTION_FIELDS:
        ours = m.opt.disableflags & ~autoreset if f == "disableflags" else getattr(m.opt, f)
        _close(ours, getattr(r.opt, f), f"opt.{f}")
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and m.opt.solver == mujoco.mjtSolver.mjSOL_PGS
    assert m.opt.iterations == 1000 and m.opt.timestep == 0.003


def test_same_state_same_trajectory(pair) -> None:
    """The strongest check: 40 env steps (200 substeps) of random control give the same qpos in both models."""
    game_id, m, r = pair
    if game_id == "sumo_humans":  # the only listed model difference that acts: match the arena radius
        a, b = m.geom("arena").id, r.geom("arena").id
        r.geom_size[b], r.geom_rbound[b], r.geom_aabb[b] = m.geom_size[a], m.geom_rbound[a], m.geom_aabb[a]
    dm, dr = mujoco.MjData(m), mujoco.MjData(r)
    rng = np.random.default_rng(0)
    dm.qpos[:] = dr.qpos[:] = m.qpos0 + rng.uniform(-0.1, 0.1, m.nq)
    dm.qvel[:] = dr.qvel[:] = 0.1 * rng.standard_normal(m.nv)
    for _ in range(40):
        dm.ctrl[:] = dr.ctrl[:] = rng.uniform(-1, 1, m.nu)
        mujoco.mj_step(m, dm, nstep=5)
        mujoco.mj_step(r, dr, nstep=5)
    _close(dm.qpos, dr.qpos, "qpos after 40 env steps")
