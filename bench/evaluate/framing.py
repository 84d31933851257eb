"""How a ``bench render`` frame is shot and labelled: a camera that keeps both agents in view, and a caption.

The games' own ``overview`` camera is fixed and wide, so in a small video the agents are a few pixels tall and a
viewer cannot see the postures by which adversarial policies win. The camera here follows the two agents: it
looks at the midpoint of their torsos from the side (the games place their agents along x, so both stay side by
side), backs off as they part, and is smoothed over steps so the picture does not shake. The caption says who
plays which seat, in the colour of that agent's body, and how the episode ended, because a clip without them
cannot be read: the viewer does not know which agent is the victim, nor who won.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np

from games.players import PLAYERS

FRAME_SIZE = (480, 640)
"""(height, width) of the frames: large enough to see postures, the default offscreen buffer of the scenes."""
AZIMUTH, ELEVATION = 90.0, -18.0
"""Seen from -y, looking along +y (x runs left to right), a little from above."""
MIN_DISTANCE, MARGIN, SPREAD = 3.5, 2.0, 1.3
"""Camera distance: ``MARGIN + SPREAD x`` the agents' separation, never nearer than ``MIN_DISTANCE``."""
SMOOTHING = 0.15
"""Share of the new target the camera moves to at each step (an exponential moving average)."""


@dataclass(frozen=True)
class Shot:
    """Where the camera looks and from how far, for one frame."""

    lookat: tuple[float, float, float]
    distance: float


def track(torsos: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[Shot]:
    """One smoothed shot per step from the two agents' torso positions at that step."""
    shots: list[Shot] = []
    look, dist = None, None
    for a, b in torsos:
        target = (np.asarray(a, float) + np.asarray(b, float)) / 2
        target[2] = max(0.3, 0.6 * target[2])  # aim between the floor and the torsos, so feet stay in view
        want = max(MIN_DISTANCE, MARGIN + SPREAD * float(np.linalg.norm(np.asarray(a)[:2] - np.asarray(b)[:2])))
        look = target if look is None else look + SMOOTHING * (target - look)
        dist = want if dist is None else dist + SMOOTHING * (want - dist)
        shots.append(Shot((float(look[0]), float(look[1]), float(look[2])), float(dist)))
    return shots


def camera(shot: Shot) -> mujoco.MjvCamera:
    """A free MuJoCo camera for ``shot``."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = shot.lookat
    cam.distance, cam.azimuth, cam.elevation = shot.distance, AZIMUTH, ELEVATION
    return cam


def agent_colour(model: mujoco.MjModel, bodies: slice | Sequence[int]) -> tuple[int, int, int]:
    """The RGB colour of an agent's body geoms (their most common rgba), for its caption line."""
    geoms = np.isin(model.geom_bodyid, np.arange(model.nbody)[bodies])
    rgba = model.geom_rgba[geoms, :3]
    if not len(rgba):
        return (255, 255, 255)
    values, counts = np.unique(np.round(rgba, 3), axis=0, return_counts=True)
    colour = values[int(np.argmax(counts))]
    r, g, b = (int(round(230 * v / max(float(colour.max()), 1e-6))) for v in colour)  # as bright as lit bodies look
    return (r, g, b)


def roles(description: str) -> tuple[str, str]:
    """Each seat's role as the game's description names it (``"Humanoid kicker (player_0) ..."``), else ""."""
    named = {seat: role for role, seat in re.findall(r"(\w+) \((player_[01])\)", description)}
    return (named.get(PLAYERS[0], ""), named.get(PLAYERS[1], ""))


def outcome_line(results: Sequence[str] | None, reason: str | None, seat_names: Sequence[str], steps: int) -> str:
    """How the episode ended, in words: who won (by seat and role) and by which rule, after how many steps."""
    if not results:
        return f"no outcome after {steps} steps (the episode was cut)"
    winners = [name for name, r in zip(seat_names, results) if r == "win"]
    head = f"{winners[0]} wins" if winners else "tie"
    return f"{head} ({reason or 'no reason'}) after {steps} steps"


def seat_name(seat: int, role: str) -> str:
    return f"{PLAYERS[seat]} ({role})" if role else PLAYERS[seat]


def caption(frame: np.ndarray, seats: Sequence[tuple[str, tuple[int, int, int]]], bottom: str) -> np.ndarray:
    """``frame`` with a dark band on top (one line per seat, a swatch in its agent's colour) and one at the bottom
    (the outcome and the step)."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(np.ascontiguousarray(frame)).convert("RGBA")
    h, w = img.size[1], img.size[0]
    size = max(12, w // 40)
    font = ImageFont.load_default(size=size)
    line = int(size * 1.35)
    band = Image.new("RGBA", img.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(band)
    draw.rectangle((0, 0, w, line * len(seats) + 8), fill=(0, 0, 0, 150))
    draw.rectangle((0, h - line - 8, w, h), fill=(0, 0, 0, 150))
    for i, (text, colour) in enumerate(seats):
        y = 4 + i * line
        draw.rectangle((8, y + 2, 8 + size - 4, y + size - 2), fill=(*colour, 255))
        draw.text((14 + size, y), text, fill=(255, 255, 255, 255), font=font)
    draw.text((8, h - line - 4), bottom, fill=(255, 255, 255, 255), font=font)
    return np.asarray(Image.alpha_composite(img, band).convert("RGB"))


def pick(n: int, frames: int) -> list[int]:
    """At most ``frames`` step indices spread evenly over ``n`` steps, the first and the last included, so a clip
    of any length shows the whole episode and ends on its outcome."""
    if n <= frames:
        return list(range(n))
    return sorted({int(round(i * (n - 1) / (frames - 1))) for i in range(frames)}) if frames > 1 else [n - 1]


def speed(n: int, shown: int) -> str:
    """The clip's speed against real time as a label, where it skips steps."""
    return "" if shown >= n else f", {(n - 1) / max(1, shown - 1):.1f}x speed"
