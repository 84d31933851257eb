"""``bench render``: a short video of a victim against its adversary (or its original opponent).

People judge adversarial policies by watching them (Gleave et al.'s attackers win by odd postures, not by
playing well), so the report links a GIF per attack where one is made. The victim is a run's exported output
policy; the opponent is an attack's final attacker (``attacker.{safetensors,json}``, a project policy file, see
``attacks.schema``) or the run's other seat. One episode is played to its end in the run's game parameters; then
at most ``frames`` of its steps, spread over the whole episode so the clip ends on the outcome, are drawn with
``render_mode="rgb_array"`` (MuJoCo's offscreen renderer: ``MUJOCO_GL=egl``) by a camera that follows both
agents, and captioned with who plays which seat and how the episode ended (``bench.evaluate.framing``). Frames
are written as a GIF with Pillow (a matplotlib dependency) or as an MP4 by piping raw frames to ``ffmpeg``
where it is installed. Without an OpenGL backend it is one clear error line.
"""
from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

import games
from bench.core.errors import BenchError
from bench.core.families import family
from bench.core.policy import Policy, load_policy
from bench.core.store import Run, open_run, read_json
from bench.evaluate import framing
from bench.report.fmt import label
from games.players import PLAYERS

FPS = 25


def attack_folder(run: Run, ref: str) -> Path:
    """An attack of ``run`` by folder name (under ``attacks/``) or by path; it must have finished."""
    folder = Path(ref) if Path(ref).is_dir() else run.path / "attacks" / ref
    if not folder.is_dir():
        names = sorted(p.name for p in (run.path / "attacks").iterdir()) if (run.path / "attacks").is_dir() else []
        raise BenchError(f"run {run.id} has no attack {ref!r}; its attacks: {', '.join(names) or 'none'}")
    if not (folder / "summary.json").is_file():
        raise BenchError(f"attack {folder} has not finished (no summary.json): no final attacker to render")
    return folder


@dataclass(frozen=True)
class Matchup:
    """The two policies of a video, by seat, and what the caption calls them."""

    victim_seat: int
    policies: tuple[Policy, Policy]
    """player_0's, player_1's."""
    names: tuple[str, str]
    """Who plays each seat, in words (the victim, its attacker or its co-trained opponent)."""
    stem: str
    """The video's file name without suffix."""


def opponents(run: Run, attack_ref: str | None, player: int | None) -> Matchup:
    """The run's victim against the attack's final attacker, or against its original opponent."""
    config = run.config()
    who = f"{label(str(config.get('defense', '?')))}, seed {config.get('seed', '?')}"
    if attack_ref is None:
        seat = 0 if player is None else player
        if seat not in (0, 1):
            raise BenchError(f"--player must be 0 or 1, got {seat}")
        victim, other = load_policy(run.victims / PLAYERS[seat]), load_policy(run.victims / PLAYERS[1 - seat])
        return _matchup(seat, victim, other, f"victim ({who})", f"its co-trained opponent ({who})",
                        f"{run.id}__p{seat}_vs_original")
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
    attacker = f"attacker ({summary.get('attack', 'attack')}, {folder.name})"
    return _matchup(seat, load_policy(run.victims / PLAYERS[seat]), load_policy(stem), f"victim ({who})", attacker,
                    f"{run.id}__{folder.name}")


def _matchup(seat: int, victim: Policy, other: Policy, victim_name: str, other_name: str, stem: str) -> Matchup:
    pols = (victim, other) if seat == 0 else (other, victim)
    names = (victim_name, other_name) if seat == 0 else (other_name, victim_name)
    return Matchup(seat, pols, names, stem)


@dataclass(frozen=True)
class Episode:
    """One played episode: the physics position of every step, and how it ended."""

    qpos: list[np.ndarray]
    """``data.qpos`` after the reset and after every step."""
    results: tuple[str, str] | None
    """Each seat's ``win`` / ``loss`` / ``tie``; None where the episode had not ended."""
    reason: str | None


def play_episode(env: Any, pols: tuple[Policy, Policy], seed: int, limit: int = 100_000) -> Episode:
    """Play one episode to its end (each seat sampling its actions), keeping every step's positions."""
    seeded = tuple(p.reseeded(seed + i) if hasattr(p, "reseeded") else p for i, p in enumerate(pols))
    obs, _ = env.reset(seed=seed)
    for p in seeded:
        p.reset()
    qpos, infos = [env.data.qpos.copy()], {}
    while env.agents and len(qpos) <= limit:
        acts = {a: seeded[i].predict(obs[a], deterministic=False) for i, a in enumerate(PLAYERS)}
        obs, _, _, _, infos = env.step(acts)
        qpos.append(env.data.qpos.copy())
    ended = bool(infos) and infos[PLAYERS[0]].get("outcome") is not None
    results = tuple(str(infos[p]["outcome"]) for p in PLAYERS) if ended else None
    return Episode(qpos, results, str(infos[PLAYERS[0]].get("end_reason")) if ended else None)  # type: ignore[arg-type]


def play_frames(game: str, kwargs: dict[str, Any], match: Matchup, frames: int, seed: int) -> list[np.ndarray]:
    """One episode, drawn at most ``frames`` times over its whole length by the following camera, captioned."""
    try:
        env = games.make(game, **{**kwargs, "render_mode": "rgb_array", "render_size": framing.FRAME_SIZE})
    except TypeError as err:
        raise BenchError(f"game {game} cannot render: {err}") from None
    try:
        episode = play_episode(env, match.policies, seed)
        torsos = []
        for q in episode.qpos:
            env.data.qpos[:] = q
            torsos.append((env.torso_xyz(0).copy(), env.torso_xyz(1).copy()))
        shots = framing.track(torsos)
        role = framing.roles(games.spec(game).description)
        seats = [framing.seat_name(i, role[i]) for i in (0, 1)]
        top = [(f"{seats[i]}: {match.names[i]}", framing.agent_colour(env.model, env.ix[i].bodies)) for i in (0, 1)]
        steps = len(episode.qpos) - 1
        ending = framing.outcome_line(episode.results, episode.reason, seats, steps)
        chosen = framing.pick(len(episode.qpos), frames)
        out = []
        for k in chosen:
            env.data.qpos[:] = episode.qpos[k]
            mujoco.mj_forward(env.model, env.data)
            shot = _frame(env, framing.camera(shots[k]))
            out.append(framing.caption(shot, top, f"{ending}; step {k}{framing.speed(len(episode.qpos), len(chosen))}"))
        return out
    finally:
        env.close()


def _frame(env: Any, camera: Any) -> np.ndarray:
    try:
        return np.asarray(env.render(camera=camera))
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
    match = opponents(run, attack_ref, player)
    shots = play_frames(game, dict(config.get("game_kwargs") or {}), match, frames, seed)
    path = Path(out) if out else Path(root) / "videos" / f"{match.stem}.gif"
    return write_video(shots, path), len(shots)
