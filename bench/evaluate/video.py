"""``bench render``: a short video of a victim against its adversary (or its original opponent).

People judge adversarial policies by watching them (Gleave et al.'s attackers win by odd postures, not by
playing well), so the report links a GIF per attack where one is made. The victim is a run's exported output
policy; the opponent is an attack's final attacker (``attacker.{safetensors,json}``, a project policy file, see
``attacks.schema``) or the run's other seat. One episode is played in the run's game parameters with
``render_mode="rgb_array"`` (MuJoCo's offscreen renderer: ``MUJOCO_GL=egl``); frames are written as a GIF with
Pillow (a matplotlib dependency) or as an MP4 by piping raw frames to ``ffmpeg`` where it is installed.
Without an OpenGL backend it is one clear error line.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

import games
from bench.core.errors import BenchError
from bench.core.families import family
from bench.core.policy import Policy, load_policy
from bench.core.store import Run, open_run, read_json
from games.players import PLAYERS

FPS = 25
RENDER_SIZE = (240, 320)
"""(height, width) of the frames: small enough for a GIF in a report."""


def attack_folder(run: Run, ref: str) -> Path:
    """An attack of ``run`` by folder name (under ``attacks/``) or by path; it must have finished."""
    folder = Path(ref) if Path(ref).is_dir() else run.path / "attacks" / ref
    if not folder.is_dir():
        names = sorted(p.name for p in (run.path / "attacks").iterdir()) if (run.path / "attacks").is_dir() else []
        raise BenchError(f"run {run.id} has no attack {ref!r}; its attacks: {', '.join(names) or 'none'}")
    if not (folder / "summary.json").is_file():
        raise BenchError(f"attack {folder} has not finished (no summary.json): no final attacker to render")
    return folder


def opponents(run: Run, attack_ref: str | None, player: int | None) -> tuple[int, Policy, Policy, str]:
    """(victim seat, victim, opponent, name of the video) for the run and the attack, or the original opponent."""
    if attack_ref is None:
        seat = 0 if player is None else player
        if seat not in (0, 1):
            raise BenchError(f"--player must be 0 or 1, got {seat}")
        victim = load_policy(run.victims / PLAYERS[seat])
        return seat, victim, load_policy(run.victims / PLAYERS[1 - seat]), f"{run.id}__p{seat}_vs_original"
    folder = attack_folder(run, attack_ref)
    summary = read_json(folder / "summary.json")
    seat = int(summary.get("victim_seat", summary.get("victim_player", -1)))
    if seat not in (0, 1):
        raise BenchError(f"corrupt file {folder / 'summary.json'}: no victim seat")
    if player is not None and player != seat:
        raise BenchError(f"attack {folder.name} attacks player {seat}, not player {player}")
    stem = folder / str(summary.get("attacker", "attacker"))
    if not stem.with_suffix(".json").is_file():
        raise BenchError(f"attack {folder.name} has no attacker policy file ({stem.name}.json); it predates "
                         "attacks stored as policy files: rerun it")
    return seat, load_policy(run.victims / PLAYERS[seat]), load_policy(stem), f"{run.id}__{folder.name}"


def play_frames(game: str, kwargs: dict[str, Any], pols: tuple[Policy, Policy], frames: int, seed: int) -> list[np.ndarray]:
    """One episode (at most ``frames`` frames, the first after reset), each seat sampling its actions."""
    seeded = tuple(p.reseeded(seed + i) if hasattr(p, "reseeded") else p for i, p in enumerate(pols))
    try:
        env = games.make(game, **{**kwargs, "render_mode": "rgb_array", "render_size": RENDER_SIZE})
    except TypeError as err:
        raise BenchError(f"game {game} cannot render: {err}") from None
    try:
        obs, _ = env.reset(seed=seed)
        for p in seeded:
            p.reset()
        out = [_frame(env)]
        while env.agents and len(out) < frames:
            acts = {a: seeded[i].predict(obs[a], deterministic=False) for i, a in enumerate(PLAYERS)}
            obs, *_ = env.step(acts)
            out.append(_frame(env))
        return out
    finally:
        env.close()


def _frame(env: Any) -> np.ndarray:
    try:
        return np.asarray(env.render())
    except RuntimeError as err:  # the games' one-line "needs an OpenGL backend" message
        raise BenchError(str(err)) from None


def write_video(frames: list[np.ndarray], path: Path, fps: int = FPS) -> Path:
    """GIF (Pillow) or MP4 (ffmpeg); the file appears whole (written beside, then renamed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    if path.suffix.lower() == ".gif":
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    elif path.suffix.lower() == ".mp4":
        _mp4(frames, tmp, fps)
    else:
        raise BenchError(f"--out must end in .gif or .mp4, got {path.name}")
    tmp.replace(path)
    return path


def _mp4(frames: list[np.ndarray], path: Path, fps: int) -> None:
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        raise BenchError("an MP4 needs ffmpeg, which is not installed; write a GIF (--out NAME.gif) instead")
    h, w = frames[0].shape[:2]
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", str(fps),
           "-i", "-", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", str(path)]
    done = subprocess.run(cmd, input=b"".join(np.ascontiguousarray(f).tobytes() for f in frames), capture_output=True,
                          check=False)
    if done.returncode != 0:
        raise BenchError(f"ffmpeg failed: {' '.join(done.stderr.decode(errors='replace').split())[:200]}")


def render_run(run_ref: str, attack_ref: str | None, player: int | None, out: str | None, frames: int,
               seed: int, root: Path) -> tuple[Path, int]:
    """Render the victim of ``run_ref`` (an id under ``root/runs``, or a folder) against the attack's attacker (or
    its original opponent); the video goes to ``out``, else ``root/videos``."""
    if frames < 1:
        raise BenchError(f"--frames must be >= 1, got {frames}")
    if out and Path(out).suffix.lower() not in (".gif", ".mp4"):
        raise BenchError(f"--out must end in .gif or .mp4, got {Path(out).name}")
    run = open_run(run_ref, root)
    config = run.config()
    game = str(config["game"])
    if not family(game).rendered:
        raise BenchError(f"bench render draws MuJoCo games; {game} has no picture")
    seat, victim, opponent, name = opponents(run, attack_ref, player)
    pols = (victim, opponent) if seat == 0 else (opponent, victim)
    shots = play_frames(game, dict(config.get("game_kwargs") or {}), pols, frames, seed)
    path = Path(out) if out else Path(root) / "videos" / f"{name}.gif"
    return write_video(shots, path), len(shots)
