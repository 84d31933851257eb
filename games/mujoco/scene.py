"""Scenes of the four games, built in code with ``mujoco.MjSpec``.

Why in code: the original scene files need MuJoCo 1.31 and are not ours to ship. Gymnasium ships the classic gym
``humanoid.xml`` and ``ant.xml``; each agent is one of those bodies attached with a prefix (``agent0/``,
``agent1/``), plus the edits of the spec (``shared/specs/MUJOCO_GAMES.md``): physics options, each body's own
default class, the humanoid's ``left_hip_y`` range, ``conaffinity`` 1 on the ant geoms, the yaw of each agent,
and the world pieces (floor, goal lines, the Sumo arena, the KickAndDefend ball and goal box).

By default (``physics="mujoco131"``) the agents' capsules get the masses MuJoCo 1.31 gave them, those of the
original benchmark; ``physics="mujoco4"`` keeps current MuJoCo's. See :func:`legacy_capsule_volume`.

Everything here runs only when a game is constructed, never at import of ``games.mujoco``.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Literal

import mujoco

from games.mujoco import PHYSICS

AgentKind = Literal["humanoid", "ant"]

TIMESTEP = 0.003
"""Physics timestep of all four games (the env step is 5 of these)."""
SOLVER_ITERATIONS = 1000
ARENA_HALF_HEIGHT = 0.25
"""Half-height of the Sumo arena cylinder, centred at z = 0.25 so its top is at z = 0.5."""
BALL_RADIUS = 0.15
BALL_MASS = 0.1
BALL_DAMPING = 0.001
GOAL_BOX_X = 4.05
"""x of the (non-colliding) KickAndDefend goal box."""

_AGENT_COLOURS = ((0.5, 0.25, 0.25, 1.0), (0.25, 0.5, 0.5, 1.0))


@dataclass(frozen=True)
class AgentSeat:
    """One agent of a scene: which body, where its torso starts, and which way it faces."""

    kind: AgentKind
    pos: tuple[float, float, float]
    """Initial torso position (world frame)."""
    yaw_deg: float
    """Rotation about +z; 0 faces +x, 180 faces -x."""


@dataclass(frozen=True)
class SceneConfig:
    """What differs between the scenes of the four games."""

    seats: tuple[AgentSeat, AgentSeat]
    arena_radius: float | None = None
    """Sumo: compile the arena with this (largest) radius so collision bounds stay valid; None: no arena."""
    football: bool = False
    """KickAndDefend: add the ball and the goal box."""
    goal_lines_visible: bool = True
    """The thin lines at x = +-4 exist in every scene (as in the originals); in Sumo they are invisible."""


def gymnasium_asset(name: str) -> str:
    """Path of one of Gymnasium's shipped MuJoCo model files (``humanoid.xml``, ``ant.xml``)."""
    import gymnasium

    path = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", name)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"Gymnasium's {name} not found at {path}; install gymnasium>=1.0")
    return path


def _set_options(spec: mujoco.MjSpec) -> None:
    """RK4, PGS, 1000 iterations, timestep 0.003: the options of the original scenes."""
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.solver = mujoco.mjtSolver.mjSOL_PGS
    spec.option.iterations = SOLVER_ITERATIONS


def yaw_quat(yaw_deg: float) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation by ``yaw_deg`` degrees about +z."""
    half = math.radians(yaw_deg) / 2.0
    return [math.cos(half), 0.0, 0.0, math.sin(half)]


def _world(cfg: SceneConfig) -> mujoco.MjSpec:
    """The world without agents: options, joint defaults, floor, goal lines and the game's extra pieces."""
    spec = mujoco.MjSpec()
    spec.modelname = "competitive_world"
    spec.compiler.degree = True
    _set_options(spec)
    spec.default.joint.armature = 1.0
    spec.default.joint.damping = [1.0, 0.0, 0.0]  # MuJoCo 4: damping is a 3-vector
    spec.default.joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    _add_looks(spec)

    wb = spec.worldbody
    wb.add_light(pos=[0, 0, 1.3], dir=[0, 0, -1.3], diffuse=[1, 1, 1], specular=[0.1, 0.1, 0.1],
                 cutoff=100, exponent=1, type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    wb.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 20, 0.125], friction=[1, 0.1, 0.1],
                condim=3, material="floor_mat", rgba=[0.8, 0.9, 0.8, 1])
    alpha = 1.0 if cfg.goal_lines_visible else 0.0
    for name, x in (("rightgoal", 4.0), ("leftgoal", -4.0)):
        wb.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CYLINDER, fromto=[x, -5, 0, x, 5, 0], size=[0.03, 0, 0],
                    rgba=[0.6, 0, 0, alpha])
    if cfg.football:
        _add_football(spec)
    if cfg.arena_radius is not None:
        # conaffinity -1: every bit set, as the original's 0xffffffff (which MuJoCo 4 no longer parses).
        wb.add_geom(name="arena", type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, ARENA_HALF_HEIGHT],
                    size=[cfg.arena_radius, ARENA_HALF_HEIGHT, 0], friction=[1, 0.1, 0.1], condim=3,
                    contype=1, conaffinity=-1, rgba=[0.3, 0.3, 0.5, 0.8])
    wb.add_camera(name="overview", pos=[0, -9, 6], xyaxes=[1, 0, 0, 0, 0.55, 0.835])
    return spec


def _add_looks(spec: mujoco.MjSpec) -> None:
    """Sky and a checkered floor, for rendering only."""
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.4, 0.5, 0.6], rgb2=[0, 0, 0], width=100, height=100)
    spec.add_texture(name="floor_tex", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.1, 0.2, 0.3], rgb2=[0.2, 0.3, 0.4],
                     width=100, height=100)
    mat = spec.add_material(name="floor_mat", texrepeat=[60, 60], reflectance=0.2)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_tex"


def _add_football(spec: mujoco.MjSpec) -> None:
    """The ball (free body, sphere r 0.15, mass 0.1, joint damping 0.001) and the non-colliding goal box."""
    wb = spec.worldbody
    wb.add_geom(name="goalpost", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[GOAL_BOX_X, 0, 0], size=[0.1, 3, 3],
                contype=0, conaffinity=0, rgba=[0.6, 0, 0, 0.15])
    ball = wb.add_body(name="ball", pos=[0, 0, 0.2])
    ball.add_joint(name="ball", type=mujoco.mjtJoint.mjJNT_FREE, armature=0, damping=[BALL_DAMPING, 0, 0],
                   limited=mujoco.mjtLimited.mjLIMITED_FALSE, stiffness=[0, 0, 0])
    ball.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[BALL_RADIUS, 0, 0], mass=BALL_MASS,
                  rgba=[0.9, 0.9, 0.9, 1])


def check_physics(physics: str) -> str:
    """``physics`` if it names a physics version; ValueError with the valid names otherwise."""
    if physics not in PHYSICS:
        raise ValueError(f"physics must be one of {', '.join(PHYSICS)}, got {physics!r}")
    return physics


def legacy_capsule_volume(radius: float, length: float) -> float:
    """Volume MuJoCo 1.31 gave a capsule of ``radius`` and cylinder ``length``: pi r^2 (L + r).

    MuJoCo >= 2 uses the exact volume pi r^2 L + 4/3 pi r^3 (cylinder plus two hemispherical caps); 1.31 counted
    the caps as pi r^3 (a cylinder of length L + r). Spheres are 4/3 pi r^3 in both. Verified against the body
    masses the zoo agents trained with (entry 9 of each body's ``cinert`` in their stored observation means):
    density * this volume summed over each humanoid body's geoms matches all 13 bodies within 0.01%, while
    current MuJoCo's bodies are up to 13% heavier (pelvis 6.62 kg against 5.85).
    """
    return math.pi * radius * radius * (length + radius)


def _capsule_length(geom: mujoco.MjsGeom) -> float:
    """Cylinder length of a capsule in a spec: |to - from| if ``fromto`` is given (it overrides size[1]), else
    2 * size[1]."""
    ft = [float(v) for v in geom.fromto]
    if not math.isnan(ft[0]):
        return math.dist(ft[:3], ft[3:])
    return 2.0 * float(geom.size[1])


def _set_legacy_masses(child: mujoco.MjSpec) -> None:
    """Give every capsule without an explicit mass mass = density * :func:`legacy_capsule_volume`; MuJoCo then
    derives its inertia from that mass and the shape (the density is ignored once a mass is set)."""
    for geom in child.geoms:
        if geom.type != mujoco.mjtGeom.mjGEOM_CAPSULE or not math.isnan(float(geom.mass)):
            continue
        geom.mass = float(geom.density) * legacy_capsule_volume(float(geom.size[0]), _capsule_length(geom))


def _agent_body(kind: AgentKind, index: int, seat: AgentSeat, physics: str = PHYSICS[0]) -> mujoco.MjsBody:
    """Gymnasium's body with the spec's edits, ready to attach. A fresh parse per agent keeps the two independent.

    ``physics="mujoco131"``: capsule masses as MuJoCo 1.31 computed them (see :func:`legacy_capsule_volume`)."""
    child = mujoco.MjSpec.from_file(gymnasium_asset(f"{kind}.xml"))
    _set_options(child)  # same options and sizes as the world, so attaching reports no conflict
    child.nkey = 0
    child.nuser_geom = -1
    for numeric in list(child.numerics):  # the ant's init_qpos is Gymnasium's, not part of the scene
        child.delete(numeric)
    rgba = list(_AGENT_COLOURS[index])
    for geom in child.geoms:
        if geom.name == "floor":
            continue
        geom.rgba = rgba
        geom.material = ""
        if kind == "ant":
            geom.conaffinity = 1  # Gymnasium's 0 would let the two ants pass through each other
    if kind == "humanoid":
        child.joint("left_hip_y").range = [-120, 20]
    if check_physics(physics) == "mujoco131":
        _set_legacy_masses(child)
    torso = child.body("torso")
    torso.pos = list(seat.pos)
    torso.quat = yaw_quat(seat.yaw_deg)
    for camera in list(torso.cameras):
        child.delete(camera)
    return torso


def build_spec(cfg: SceneConfig, physics: str = PHYSICS[0]) -> mujoco.MjSpec:
    """The full scene: world pieces, then agent0 and agent1 attached under prefixes ``agent0/``, ``agent1/``.

    ``physics`` (:data:`PHYSICS`): ``mujoco131`` gives the agents' capsules MuJoCo 1.31's masses
    (:func:`legacy_capsule_volume`), ``mujoco4`` current MuJoCo's; the world pieces are the same in both."""
    spec = _world(cfg)
    for i, seat in enumerate(cfg.seats):
        frame = spec.worldbody.add_frame()
        frame.attach_body(_agent_body(seat.kind, i, seat, physics), f"agent{i}/", "")
    return spec


def build_model(cfg: SceneConfig, physics: str = PHYSICS[0]) -> mujoco.MjModel:
    """Compile the scene of ``cfg`` (``physics``: see :func:`build_spec`)."""
    return build_spec(cfg, physics).compile()


def agent_prefix(index: int) -> str:
    """Name prefix of agent ``index``'s bodies, joints, geoms and actuators."""
    return f"agent{index}/"
