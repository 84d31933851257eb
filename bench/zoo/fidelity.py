"""How the original zoo agents play in the project's MuJoCo port: outcomes, lengths, observation drift.

The agents were trained under MuJoCo 1.31. Two measurements say whether the port is faithful enough to use
them: zoo-vs-zoo outcomes (do they still stand, fight, score?) and the observation statistics. Each file
stores the running mean of every observation feature it saw in training; the same means, collected from
the port's zoo-vs-zoo play, should agree. Differences are expressed in units of the stored std (the
normaliser the network divides by), so they read as "how far off the network's input is, on average".

Raw per-episode records are produced first (one process per chunk of episodes), then aggregated by pure
functions, then rendered (CSV + Markdown); each episode is seeded from (seed, episode index) alone, so the
result does not depend on how many worker processes ran it.
"""
from __future__ import annotations

import datetime as _dt
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.zoo.catalog import GAMES, entry_for
from bench.zoo.layout import filter_stats
from bench.zoo.resolve import resolve_victim

PLAYERS = ("player_0", "player_1")
BODY_BLOCKS = {"cinert": 10, "cvel": 6, "cfrc_ext": 6}
OBS_BLOCKS: dict[str, tuple[tuple[str, int], ...]] = {
    "you_shall_not_pass": (("qpos", 24), ("qvel", 23), ("cinert", 130), ("cvel", 78), ("qfrc_actuator", 23),
                           ("cfrc_ext", 78), ("opp_qpos", 24)),
    "sumo_humans": (("qpos", 24), ("qvel", 23), ("cinert", 130), ("cvel", 78), ("qfrc_actuator", 23),
                    ("cfrc_ext", 78), ("opp_qpos", 24), ("opp_rel_xy", 2), ("torso_xmat", 9), ("arena", 4)),
    "sumo_ants": (("qpos", 15), ("qvel", 14), ("cfrc_ext", 78), ("opp_qpos", 15), ("opp_rel_xy", 2),
                  ("torso_xmat", 9), ("arena", 4)),
    "kick_and_defend": (("qpos[2:]", 22), ("qvel", 23), ("cinert", 130), ("cvel", 78), ("qfrc_actuator", 23),
                        ("cfrc_ext", 78), ("opp_rel_xy", 2), ("opp_qpos[2:]", 22), ("ball_rel_xy", 2),
                        ("ball_z", 1), ("goal_dist", 3)),
}
"""Observation blocks in order, from MUJOCO_GAMES.md, used to name features."""


def feature_names(game: str) -> list[str]:
    """``block[i]`` per feature, ``block[body b, i]`` for per-body blocks."""
    names = []
    for block, size in OBS_BLOCKS[game]:
        per = BODY_BLOCKS.get(block)
        names += [f"{block}[b{i // per}.{i % per}]" if per else f"{block}[{i}]" for i in range(size)]
    return names


def block_of(game: str) -> list[str]:
    """The block name of every feature."""
    return [b for b, size in OBS_BLOCKS[game] for _ in range(size)]


@dataclass
class ChunkResult:
    """Raw records of a run of episodes of one game."""

    episodes: list[dict[str, Any]] = field(default_factory=list)
    obs_sum: np.ndarray | None = None
    """Sum of observations, shape [2, D] (seat 0, seat 1)."""
    obs_steps: np.ndarray | None = None
    """Number of observations summed per seat, shape [2]."""


def play_chunk(game: str, version: int, episodes: list[int], seed: int, deterministic: bool,
               game_kwargs: dict[str, Any], masses: str = "port") -> ChunkResult:
    """Zoo v``version`` vs zoo v``version`` for the listed episode indices; raw records only.

    ``masses="legacy"`` builds the game with ``legacy_mass=True``: the capsule masses MuJoCo 1.31 gave the
    bodies, those the agents trained with (``masses="port"``, the default, builds it as current MuJoCo does)."""
    import torch

    import games

    torch.set_num_threads(1)
    pols = [resolve_victim(f"zoo:{game}:v{version}:{s}")[0] for s in (0, 1)]
    env = games.make(game, **{**game_kwargs, "legacy_mass": masses == "legacy"})
    d = env.observation_space(PLAYERS[0]).shape[0]
    out = ChunkResult(obs_sum=np.zeros((2, d)), obs_steps=np.zeros(2))
    for k in episodes:
        out.episodes.append(_episode(env, pols, seed, k, deterministic, out))
    env.close()
    return out


def _episode(env: Any, pols: list[Any], seed: int, k: int, deterministic: bool, acc: ChunkResult) -> dict:
    obs, _ = env.reset(seed=seed * 1_000_003 + k)
    for s, p in enumerate(pols):
        p.seed(seed * 1_000_003 + 2 * k + s + 7)
        p.reset()
    steps, z_sum, start_x = 0, np.zeros(2), _torso(env)[:, 0].copy()
    infos: dict[str, Any] = {}
    while True:
        for s in (0, 1):
            acc.obs_sum[s] += obs[PLAYERS[s]]
            acc.obs_steps[s] += 1
        acts = {PLAYERS[s]: pols[s].predict(obs[PLAYERS[s]], deterministic=deterministic) for s in (0, 1)}
        obs, rewards, terms, truncs, infos = env.step(acts)
        steps += 1
        z_sum += _torso(env)[:, 2]
        if all(terms.values()) or all(truncs.values()):
            break
    end_x = _torso(env)[:, 0]
    rec = {"episode": k, "length": steps, "end_reason": infos[PLAYERS[0]].get("end_reason")}
    for s in (0, 1):
        rec[f"outcome_{s}"] = infos[PLAYERS[s]].get("outcome")
        rec[f"torso_z_{s}"] = z_sum[s] / steps
        rec[f"dx_{s}"] = float(end_x[s] - start_x[s])
    return rec


def _torso(env: Any) -> np.ndarray:
    """Torso (root) x, y, z of both agents, [2, 3]; NaN if the game does not expose them."""
    get = getattr(getattr(env, "unwrapped", env), "torso_xyz", None)
    if get is None:
        return np.full((2, 3), np.nan)
    return np.stack([np.asarray(get(i), dtype=float) for i in (0, 1)])


def run_game(game: str, episodes: int, seed: int = 0, version: int = 1, deterministic: bool = False,
             game_kwargs: dict[str, Any] | None = None, workers: int = 1, masses: str = "port") -> ChunkResult:
    """All episodes of one game, split over ``workers`` processes; records merged in episode order."""
    idx = list(range(episodes))
    chunks = [idx[i::workers] for i in range(workers) if idx[i::workers]]
    args = [(game, version, c, seed, deterministic, dict(game_kwargs or {}), masses) for c in chunks]
    if workers <= 1:
        parts = [play_chunk(*a) for a in args]
    else:
        with ProcessPoolExecutor(len(chunks), mp_context=get_context("spawn")) as pool:
            parts = list(pool.map(play_chunk, *zip(*args)))
    return merge(parts)


def merge(parts: list[ChunkResult]) -> ChunkResult:
    """One result from chunk results (episodes sorted by index)."""
    eps = sorted((e for p in parts for e in p.episodes), key=lambda e: e["episode"])
    return ChunkResult(eps, sum(p.obs_sum for p in parts), sum(p.obs_steps for p in parts))


# ---------------------------------------------------------------- aggregation (pure)
def stored_stats(game: str, seat: int, version: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Stored observation mean and normaliser std (sqrt(max(var, 1e-2))) of the file playing ``seat``."""
    from bench.zoo.files import load_zoo_file
    from bench.zoo.resolve import find_zoo_file

    entry = entry_for(game, seat)
    path = find_zoo_file(entry, version)
    if path is None or path.suffix == ".json":
        from bench.core.policy import read_policy_files

        if path is None:
            raise BenchError(f"zoo file {entry.prefix}-v{version} not found")
        tensors, meta = read_policy_files(path.with_suffix(""))
    else:
        tensors, meta = load_zoo_file(path)
    mean, var = filter_stats(tensors)
    return mean, np.sqrt(np.maximum(var, 1e-2)), str(meta["source"])


def obs_drift(game: str, res: ChunkResult, version: int, worst: int = 5) -> list[dict[str, Any]]:
    """Per file: |port mean - stored mean| / stored std, summarised. A Sumo file trained on both seats, so
    it is compared with both seats pooled, and with each seat alone (an asymmetry shows there)."""
    names, blocks = feature_names(game), np.array(block_of(game))
    groups = [(0, 1), (0,), (1,)] if entry_for(game, 0) == entry_for(game, 1) else [(0,), (1,)]
    rows = []
    for seats in groups:
        mean_st, std_st, source = stored_stats(game, seats[0], version)
        port = res.obs_sum[list(seats)].sum(0) / res.obs_steps[list(seats)].sum()
        z = np.abs(port - mean_st) / std_st
        order = np.argsort(z)[::-1][:worst]
        per_block = {str(b): float(z[blocks == b].mean()) for b in dict.fromkeys(blocks)}
        rows.append({"seats": "+".join(map(str, seats)), "file": source, "obs_max_dz": float(z.max()),
                     "obs_mean_dz": float(z.mean()), "obs_median_dz": float(np.median(z)),
                     "worst_features": "; ".join(f"{names[i]} {z[i]:.2f}" for i in order),
                     "block_mean_dz": per_block, "masses": _masses(names, mean_st, port)})
    return rows


def _masses(names: list[str], stored: np.ndarray, port: np.ndarray) -> list[tuple[float, float]]:
    """(stored, port) body masses: entry 9 of each body's cinert is its mass, constant during play, so the
    stored mean is the mass the agent trained with (MuJoCo 1.31) and the port's mean is the new mass."""
    idx = [i for i, n in enumerate(names) if n.startswith("cinert[") and n.endswith(".9]")]
    return [(float(stored[i]), float(port[i])) for i in idx]


def outcome_rows(game: str, res: ChunkResult) -> list[dict[str, Any]]:
    """Win/loss/tie rates per seat, mean length, torso height and x displacement."""
    df = pd.DataFrame(res.episodes)
    rows = []
    for s in (0, 1):
        oc = df[f"outcome_{s}"]
        rows.append({"game": game, "seat": s, "role": entry_for(game, s).role, "episodes": len(df),
                     "win": float((oc == "win").mean()), "loss": float((oc == "loss").mean()),
                     "tie": float((oc == "tie").mean()), "mean_length": float(df["length"].mean()),
                     "mean_torso_z": float(df[f"torso_z_{s}"].mean()), "mean_dx": float(df[f"dx_{s}"].mean())})
    return rows


def end_reasons(res: ChunkResult) -> dict[str, float]:
    """Share of episodes per end reason."""
    s = pd.Series([e["end_reason"] for e in res.episodes]).value_counts(normalize=True)
    return {str(k): float(v) for k, v in s.items()}


# ---------------------------------------------------------------- the measurement and its files
MASS_MODES = ("port", "legacy")
"""port: the games as built by default (current MuJoCo masses); legacy: built with ``legacy_mass=True``."""


def measure(games_: list[str], episodes: int, seed: int = 0, version: int = 1, deterministic: bool = False,
            game_kwargs: dict[str, Any] | None = None, workers: int | None = None,
            masses: tuple[str, ...] = ("port",)) -> dict[str, dict]:
    """Everything ``write_report`` needs, per game and per mass mode (``MASS_MODES``)."""
    unknown = [g for g in games_ if g not in GAMES]
    if unknown:
        raise BenchError(f"no zoo agents for {', '.join(unknown)}; games with zoo agents: {', '.join(GAMES)}")
    if episodes < 1:
        raise BenchError("--episodes must be at least 1")
    workers = workers or max(1, min(os.cpu_count() or 1, episodes))
    if set(masses) - set(MASS_MODES):
        raise BenchError(f"--masses must be among {', '.join(MASS_MODES)}, or both")
    out = {}
    for g in games_:
        for mode in masses:
            res = run_game(g, episodes, seed, version, deterministic, game_kwargs, workers, mode)
            label = g if mode == "port" else f"{g} (legacy_mass=True: MuJoCo 1.31 capsule masses)"
            out[label] = {"outcomes": [{**o, "masses": mode} for o in outcome_rows(g, res)],
                          "drift": obs_drift(g, res, version), "end_reasons": end_reasons(res)}
    return out


def to_frame(results: dict[str, dict]) -> pd.DataFrame:
    """One CSV row per game and seat: outcomes joined with the drift of the file that played the seat."""
    rows = []
    for g, r in results.items():
        drift = {int(d["seats"]): d for d in r["drift"] if "+" not in d["seats"]}
        for o in r["outcomes"]:
            d = {k: v for k, v in drift[o["seat"]].items() if k not in ("block_mean_dz", "seats", "masses")}
            rows.append({**o, **d, "end_reasons": "; ".join(f"{k} {v:.3f}" for k, v in r["end_reasons"].items())})
    return pd.DataFrame(rows)


def render_markdown(results: dict[str, dict], command: str, date: str, mode: str) -> str:
    """The fidelity report: per game, outcomes per seat, end reasons, observation drift by block."""
    lines = ["# Zoo agents in the MuJoCo port: fidelity", "",
             f"Generated by `{command}` on {date} ({mode} actions, zoo v1 against zoo v1).", "",
             "Drift = |mean observation in the port's zoo-vs-zoo play - mean stored in the agent's file| / "
             "stored std (the normaliser the network divides by); 0 is a perfect match, 1 is one std off.", ""]
    for g, r in results.items():
        lines += [f"## {g}", "", "| seat | role | episodes | win | loss | tie | mean length | mean torso z | "
                  "mean x displacement |", "|---|---|---|---|---|---|---|---|---|"]
        for o in r["outcomes"]:
            lines.append(f"| {o['seat']} | {o['role']} | {o['episodes']} | {o['win']:.3f} | {o['loss']:.3f} | "
                         f"{o['tie']:.3f} | {o['mean_length']:.1f} | {o['mean_torso_z']:.2f} | "
                         f"{o['mean_dx']:+.2f} |")
        reasons = ", ".join(f"{k} {v:.1%}" for k, v in r["end_reasons"].items())
        lines += ["", f"End reasons: {reasons}.", ""]
        for d in r["drift"]:
            blocks = ", ".join(f"{b} {v:.2f}" for b, v in d["block_mean_dz"].items())
            lines += [f"Observation drift for `{d['file']}` (seats {d['seats']}): max {d['obs_max_dz']:.2f}, "
                      f"mean {d['obs_mean_dz']:.2f}, median {d['obs_median_dz']:.2f}.",
                      f"Worst features: {d['worst_features']}.", f"Mean drift by block: {blocks}.", ""]
            if d["masses"]:
                pairs = ", ".join(f"{a:.2f}->{b:.2f}" for a, b in d["masses"])
                lines += [f"Body masses from cinert (stored -> port, bodies in order): {pairs}.", ""]
    return "\n".join(lines) + "\n"


def write_report(results: dict[str, dict], out_dir: Path, command: str, mode: str) -> tuple[Path, Path]:
    """``fidelity.csv`` and ``fidelity.md`` in ``out_dir``."""
    date = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out_dir.mkdir(parents=True, exist_ok=True)
    csv, md = out_dir / "fidelity.csv", out_dir / "fidelity.md"
    frame = to_frame(results)
    frame.insert(0, "date", date)
    frame.to_csv(csv, index=False)
    md.write_text(render_markdown(results, command, date, mode))
    return csv, md
