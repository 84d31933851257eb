"""The video camera keeps both agents in view and the caption says who plays which seat and who won.

Pure functions of positions and strings, so no OpenGL backend is needed; the rendered video itself is checked in
``test_render.py``.
"""
from __future__ import annotations

import numpy as np
import pytest

import games
from bench.evaluate import framing


def test_the_camera_settles_on_the_agents_midpoint_and_backs_off_as_they_part() -> None:
    near = [(np.array([0.0, 0.0, 1.0]), np.array([2.0, 0.0, 1.0]))] * 60
    far = [(np.array([-3.0, 1.0, 1.0]), np.array([5.0, 1.0, 1.0]))] * 60
    shots = framing.track(near + far)
    assert shots[59].lookat[:2] == pytest.approx((1.0, 0.0), abs=1e-3)
    assert shots[59].distance == pytest.approx(framing.MARGIN + framing.SPREAD * 2.0, rel=1e-3)
    assert shots[-1].lookat[:2] == pytest.approx((1.0, 1.0), abs=1e-3)
    assert shots[-1].distance == pytest.approx(framing.MARGIN + framing.SPREAD * 8.0, rel=1e-3)
    steps = [abs(a.distance - b.distance) for a, b in zip(shots[59:], shots[60:])]
    assert max(steps) < 0.2 * (shots[-1].distance - shots[59].distance)  # smoothed: no jump


def test_frames_span_the_whole_episode_and_end_on_its_last_step() -> None:
    assert framing.pick(10, 150) == list(range(10))
    chosen = framing.pick(1000, 150)
    assert len(chosen) == 150 and chosen[0] == 0 and chosen[-1] == 999
    assert framing.pick(1000, 1) == [999]
    assert framing.speed(210, 100) == ", 2.1x speed" and framing.speed(10, 150) == ""


def test_caption_names_each_seats_role_and_the_winner() -> None:
    role = framing.roles(games.spec("you_shall_not_pass").description)
    assert role == ("blocker", "runner")
    seats = [framing.seat_name(i, role[i]) for i in (0, 1)]
    assert framing.outcome_line(("loss", "win"), "passed", seats, 120) == "player_1 (runner) wins (passed) after 120 steps"
    assert framing.outcome_line(("tie", "tie"), "timeout", seats, 500).startswith("tie (timeout)")
    assert "cut" in framing.outcome_line(None, None, seats, 30)
    assert framing.roles(games.spec("sumo_ants").description) == ("", "")


def test_the_caption_is_drawn_on_the_frame_without_resizing_it() -> None:
    frame = np.full((480, 640, 3), 200, np.uint8)
    out = framing.caption(frame, [("player_0: victim", (230, 0, 0)), ("player_1: attacker", (0, 0, 230))], "tie")
    assert out.shape == frame.shape
    assert out[5:40].mean() < frame[5:40].mean() and out[-10:].mean() < frame[-10:].mean()  # the two bands
    assert (out[200:280] == frame[200:280]).all()  # the middle of the picture is untouched
    red = (out[:60, :40, 0] > 150) & (out[:60, :40, 2] < 80)
    assert red.any(), "the first seat's swatch is missing"
