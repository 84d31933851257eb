"""Where each agent of a competitive MuJoCo scene lives in the compiled model (index slices, masses, geom masks)
and live views of its observation pieces into the state of N games: computed once, so a step only reads views."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from games.mujoco.scene import agent_prefix


@dataclass(frozen=True)
class AgentIndex:
    """Where one agent lives in the compiled model; computed once, used by slicing every step."""

    qpos: slice
    qvel: slice
    bodies: slice
    ctrl: slice
    torso: int
    """Body id of the torso (root of the agent's tree)."""
    root: int
    """qpos address of the free joint (x, y, z, then the quaternion)."""
    mass: np.ndarray
    """Body masses divided by their sum: weights of the centre of mass."""
    ctrl_low: np.ndarray
    ctrl_high: np.ndarray
    geoms: np.ndarray
    """Boolean mask over all geoms: True for this agent's geoms."""


def _contiguous(ids: np.ndarray, what: str) -> slice:
    if ids.size == 0 or np.any(np.diff(ids) != 1):
        raise ValueError(f"agent {what} are not contiguous: {ids}")
    return slice(int(ids[0]), int(ids[-1]) + 1)


def agent_index(model: mujoco.MjModel, index: int) -> AgentIndex:
    """Index slices of agent ``index`` (its bodies are the tree under ``agent{index}/torso``)."""
    torso = model.body(agent_prefix(index) + "torso").id
    bodies = np.flatnonzero(model.body_rootid == torso)
    joints = np.flatnonzero(np.isin(model.jnt_bodyid, bodies))
    qpos_ids = np.concatenate([np.arange(model.jnt_qposadr[j], model.jnt_qposadr[j] + _qpos_width(model, j))
                               for j in joints])
    dof_ids = np.flatnonzero(np.isin(model.dof_jntid, joints))
    acts = np.flatnonzero(np.isin(model.actuator_trnid[:, 0], joints)
                          & (model.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT))
    mass = model.body_mass[bodies]
    return AgentIndex(
        qpos=_contiguous(qpos_ids, "qpos"), qvel=_contiguous(dof_ids, "dofs"), bodies=_contiguous(bodies, "bodies"),
        ctrl=_contiguous(acts, "actuators"), torso=int(torso), root=int(model.jnt_qposadr[joints[0]]),
        mass=mass / mass.sum(), ctrl_low=model.actuator_ctrlrange[acts, 0].copy(),
        ctrl_high=model.actuator_ctrlrange[acts, 1].copy(), geoms=np.isin(model.geom_bodyid, bodies))


def _qpos_width(model: mujoco.MjModel, joint: int) -> int:
    kind = int(model.jnt_type[joint])
    return 7 if kind == int(mujoco.mjtJoint.mjJNT_FREE) else 4 if kind == int(mujoco.mjtJoint.mjJNT_BALL) else 1



@dataclass(frozen=True)
class SeatViews:
    """Live ``(N, k)`` views of one agent's observation pieces in N games (they follow the simulation).

    Built once: slicing the state anew every step costs more than the concatenation. A view that would have to
    be a copy is refused at construction, since a copy would silently freeze."""

    qpos: np.ndarray
    qvel: np.ndarray
    cinert: np.ndarray
    """10 per body."""
    cvel: np.ndarray
    """6 per body."""
    qfrc_actuator: np.ndarray
    cfrc: np.ndarray
    """``cfrc_ext``, 6 per body (the contact cost)."""
    cfrc_clipped: np.ndarray
    """6 per body, clipped to [-1, 1] (refreshed before each observation)."""
    xmat: np.ndarray
    """Torso orientation, 9."""

    @staticmethod
    def of(ix: AgentIndex, a: Any) -> "SeatViews":
        """The views of the agent at ``ix`` into ``a`` (a ``games.mujoco.rules.GameArrays``)."""
        b = ix.bodies
        return SeatViews(qpos=a.qpos[:, ix.qpos], qvel=a.qvel[:, ix.qvel], cinert=_rows(a.cinert[:, b]),
                         cvel=_rows(a.cvel[:, b]), qfrc_actuator=a.qfrc_actuator[:, ix.qvel],
                         cfrc=_rows(a.cfrc_ext[:, b]), cfrc_clipped=_rows(a.cfrc_clipped[:, b]),
                         xmat=a.xmat[:, ix.torso])


def _rows(block: np.ndarray) -> np.ndarray:
    """``block`` (N, bodies, k) as (N, bodies * k), a view of the same memory."""
    flat = block.reshape(len(block), -1)
    if not np.shares_memory(flat, block):
        raise ValueError("a per-body block of the state is not viewable as rows")
    return flat
