"""Support for the MuJoCo game tests (no tests here): the registered ids, reference scenes, a frozen-physics hook."""
from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

import games

MUJOCO_IDS = sorted(gid for gid, s in games.all_specs().items() if s.family == "mujoco")
SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
SCENES = SHARED / "reference" / "gym_compete" / "scenes"
REFERENCE_SCENE = {
    "you_shall_not_pass": "world_body.humanoid_body.humanoid_body.xml",
    "kick_and_defend": "world_body_football.humanoid_body.humanoid_body.xml",
    "sumo_humans": "world_body_arena.humanoid_body.humanoid_body.xml",
    "sumo_ants": "world_body_arena.ant_body.ant_body.xml",
}


def reference_model(game_id: str) -> mujoco.MjModel:
    """Compile the original scene of ``game_id`` under MuJoCo 4, skipping when shared/ is absent.

    Two attributes MuJoCo 4 rejects are rewritten in the text (in the test only): ``conaffinity="0xffffffff"``
    (no longer parsed) becomes ``-1`` (the same bits), and ``<quality numarrows=...>`` (a removed visual
    setting) is dropped.
    """
    path = SCENES / REFERENCE_SCENE[game_id]
    if not path.is_file():
        pytest.skip(f"reference scenes not found at {SCENES} (the shared/ folder beside the repo)")
    text = path.read_text().replace('conaffinity="0xffffffff"', 'conaffinity="-1"')
    text = re.sub(r'<quality\s+numarrows="\d+"\s*/>', "", text)
    return mujoco.MjModel.from_xml_string(text)


def freeze(env) -> None:
    """Replace the env's physics step by a kinematics-only update, so a hand-written state is judged as written.

    Contacts and ``cfrc_ext`` are still computed (``mj_forward`` + ``mj_rnePostConstraint``), time does not pass.
    """
    def advance() -> None:
        mujoco.mj_forward(env.model, env.data)
        mujoco.mj_rnePostConstraint(env.model, env.data)

    env._advance = advance


def zero_actions(env) -> dict[str, np.ndarray]:
    return {p: np.zeros(env.action_space(p).shape, dtype=np.float32) for p in env.possible_agents}


def set_root(env, agent: int, x: float | None = None, y: float | None = None, z: float | None = None) -> None:
    """Write agent ``agent``'s root x, y, z (None keeps a coordinate) and refresh the kinematics."""
    root = env.ix[agent].root
    for k, v in enumerate((x, y, z)):
        if v is not None:
            env.data.qpos[root + k] = v
    mujoco.mj_forward(env.model, env.data)
