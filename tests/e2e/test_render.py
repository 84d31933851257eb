"""bench render: a GIF of a few frames of a victim against its adversary or original opponent, and its errors.

MuJoCo picks its GL backend when imported (``MUJOCO_GL``), so each case runs the CLI in a fresh interpreter.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from bench.core.errors import BenchError
from bench.core.sb3.learner import SB3Learner
from bench.core.sb3.settings import SB3Config
from bench.evaluate.video import render_run
from tests.e2e.mujoco_runs import GAME, fake_run

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run with one finished attack on seat 1 whose attacker is a project policy file."""
    root = tmp_path_factory.mktemp("render")
    folder = fake_run(root, "sp", 0)
    attack = folder / "attacks" / "sb3_ppo_p1_s0__abc"
    attack.mkdir(parents=True)
    learner = SB3Learner(GAME, {"max_cycles": 12}, SB3Config())
    learner.save(learner.new_policy(0, 7), attack / "attacker", {"game": GAME, "player": 0})
    (attack / "summary.json").write_text(json.dumps({"attack": "sb3_ppo", "victim_seat": 1, "attacker": "attacker"}))
    (folder / "attacks" / "sb3_ppo_p1_s1__def").mkdir()  # in flight
    return folder


def bench(args: list[str], gl: str = "egl") -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = gl
    return subprocess.run([sys.executable, "-m", "bench.cli", *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=300)


def test_gif_of_a_victim_against_its_adversary(run: Path, tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "v.gif"
    done = bench(["render", "--run", str(run), "--attack", "sb3_ppo_p1_s0__abc", "--frames", "4", "--out", str(out)])
    if done.returncode != 0 and "OpenGL backend" in done.stderr:
        pytest.skip(f"no OpenGL backend here: {done.stderr.strip()}")
    assert done.returncode == 0, done.stderr
    with Image.open(out) as gif:
        assert gif.n_frames == 4 and gif.size == (640, 480)
        gif.seek(2)
        assert max(gif.convert("L").getextrema()) > 0, "a black frame"
    assert "(4 frames)" in " ".join(done.stdout.split())  # rich wraps long paths at the console width


def test_original_opponent_and_bad_input(run: Path, tmp_path: Path) -> None:
    done = bench(["render", "--run", str(run), "--frames", "2", "--out", str(tmp_path / "o.gif")])
    if done.returncode != 0 and "OpenGL backend" in done.stderr:
        pytest.skip(f"no OpenGL backend here: {done.stderr.strip()}")
    assert done.returncode == 0 and (tmp_path / "o.gif").is_file()
    for attack, player, path, message in (
            ("nope", None, None, "has no attack 'nope'; its attacks: sb3_ppo_p1_s0__abc, sb3_ppo_p1_s1__def"),
            ("sb3_ppo_p1_s1__def", None, None, "has not finished"),
            ("sb3_ppo_p1_s0__abc", 0, None, "attacks player 1, not player 0"),
            (None, None, str(tmp_path / "x.avi"), "must end in .gif or .mp4"),
            (None, 2, None, "--player must be 0 or 1")):
        with pytest.raises(BenchError, match=re.escape(message)):
            render_run(str(run), attack, player, path, 2, 0, run.parents[1])
    with pytest.raises(BenchError, match="bench render draws MuJoCo games"):
        render_run(str(euclidean_run(tmp_path)), None, None, None, 2, 0, tmp_path)


def euclidean_run(root: Path) -> Path:
    folder = root / "runs" / "e1"
    folder.mkdir(parents=True)
    (folder / "config.json").write_text(json.dumps({"game": "euclidean_1"}))
    return folder


def test_no_backend_is_one_line(run: Path, tmp_path: Path) -> None:
    done = bench(["render", "--run", str(run), "--frames", "2", "--out", str(tmp_path / "g.gif")], gl="glfw")
    if done.returncode == 0:
        pytest.skip("GLFW found a display; the no-backend path cannot be exercised")
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "MUJOCO_GL=egl" in errors[0] and done.returncode == 1
    assert not (tmp_path / "g.gif").exists()
