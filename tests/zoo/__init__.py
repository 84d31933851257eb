"""Tests of the zoo port; zoo files are read from the shared reference folder, never committed."""
from __future__ import annotations

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared"
ZOO_DIR = SHARED / "reference" / "gym_compete" / "agent_zoo"

# Observation and action sizes of the zoo agents, from MUJOCO_GAMES.md (not from the games).
SPEC_SIZES = {"sumo_ants": (137, 8), "sumo_humans": (395, 17), "kick_and_defend": (384, 17),
              "you_shall_not_pass": (380, 17)}


def zoo_file(name: str) -> Path:
    """Path of a shared zoo file, or skip the test when the shared folder is absent."""
    path = ZOO_DIR / name
    if not path.is_file():
        pytest.skip(f"shared zoo file {path} not available")
    return path


def require_game(game_id: str) -> None:
    """Skip when the MuJoCo game is not (yet) registered."""
    import games

    try:
        games.spec(game_id)
    except KeyError:
        pytest.skip(f"game {game_id} not registered")
