"""How the original zoo agents play in the project's MuJoCo port: outcomes per seat, lengths, end reasons,
observation drift, and what the agents' own value heads expected.

The agents were trained under MuJoCo 1.31, whose capsule masses are the games' default physics. Three
measurements say whether the port is faithful enough to use them:

* zoo-vs-zoo outcomes per seat, with 95% Clopper-Pearson intervals (do they still stand, fight, score?), for
  every version a game has (vN against vN);
* the observation statistics: each file stores the running mean of every feature it saw in training; the same
  means, collected from the port's play, should agree (differences in units of the stored std);
* for the Sumo games, where one file plays both seats, the value head's prediction before the agents first
  touch, per seat, and the same games with the start sides swapped (``swap_sides``): a seat asymmetry that
  the value head predicts, and that moves with the start side, is a property of the file, not of the port.
  So results are reported per seat, never pooled.

Raw per-episode records are produced first (one process per chunk of episodes), then aggregated by pure
functions here, then rendered (CSV + Markdown) by ``bench.zoo.fidelity_report``; each episode is seeded from (seed, episode index) alone, so the
result does not depend on how many worker processes ran it.
"""
from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from multiprocessing import get_context
from typing import Any

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.core.outcomes import OUTCOMES, count, rate_interval
from bench.zoo.catalog import GAMES, entries_for, entry_for
from bench.zoo.layout import filter_stats
from bench.zoo.resolve import resolve_victim
from games.players import PLAYERS

PHYSICS = ("mujoco131", "mujoco4")
"""The games' physics versions (``games.mujoco.PHYSICS``; the first is the games' default)."""
SUMO = ("sumo_humans", "sumo_ants")
"""Games whose two seats are played by one file: the value heads are read there."""
SWAP_GAMES = ("sumo_humans",)
"""Games also played with the start sides swapped: SumoHumans, whose seat asymmetry is in question (the two
ants start with the same facing, so swapping their sides tells less, and costs as much)."""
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


@dataclass(frozen=True)
class Job:
    """One zoo-vs-zoo measurement: a game, the version playing both seats, its physics and start sides."""

    game: str
    version: int
    episodes: int
    physics: str = PHYSICS[0]
    swap_sides: bool = False
    """Sumo only: each agent starts in the other's box and facing (``games.mujoco.sumo``)."""

    @property
    def label(self) -> str:
        sides = ", sides swapped" if self.swap_sides else ""
        return f"{self.game} v{self.version} vs v{self.version} ({self.physics}{sides})"


@dataclass
class ChunkResult:
    """Raw records of a run of episodes of one job."""

    episodes: list[dict[str, Any]] = field(default_factory=list)
    obs_sum: np.ndarray | None = None
    """Sum of observations, shape [2, D] (seat 0, seat 1)."""
    obs_steps: np.ndarray | None = None
    """Number of observations summed per seat, shape [2]."""


def play_chunk(job: Job, episodes: list[int], seed: int, deterministic: bool,
               game_kwargs: dict[str, Any]) -> ChunkResult:
    """Zoo v``job.version`` against itself for the listed episode indices; raw records only."""
    import torch

    import games

    torch.set_num_threads(1)
    pols = [resolve_victim(f"zoo:{job.game}:v{job.version}:{s}")[0] for s in (0, 1)]
    kwargs = {**game_kwargs, "physics": job.physics}
    if job.swap_sides:
        kwargs["swap_sides"] = True
    env = games.make(job.game, **kwargs)
    d = env.observation_space(PLAYERS[0]).shape[0]
    out = ChunkResult(obs_sum=np.zeros((2, d)), obs_steps=np.zeros(2))
    for k in episodes:
        out.episodes.append(_episode(env, pols, seed, k, deterministic, job.game in SUMO, out))
    env.close()
    return out


def _episode(env: Any, pols: list[Any], seed: int, k: int, deterministic: bool, values: bool,
             acc: ChunkResult) -> dict[str, Any]:
    """One episode; with ``values`` the value head of each seat is read at every step before first contact."""
    obs, _ = env.reset(seed=seed * 1_000_003 + k)
    for s, p in enumerate(pols):
        p.seed(seed * 1_000_003 + 2 * k + s + 7)
        p.reset()
    steps, z_sum, start_x = 0, np.zeros(2), _torso(env)[:, 0].copy()
    pre_contact: list[list[float]] = [[], []]
    infos: dict[str, Any] = {}
    while True:
        for s in (0, 1):
            acc.obs_sum[s] += obs[PLAYERS[s]]
            acc.obs_steps[s] += 1
            if values and not env.touched:
                pre_contact[s].append(pols[s].value(obs[PLAYERS[s]]))
        acts = {PLAYERS[s]: pols[s].predict(obs[PLAYERS[s]], deterministic=deterministic) for s in (0, 1)}
        obs, _, terms, truncs, infos = env.step(acts)
        steps += 1
        z_sum += _torso(env)[:, 2]
        if all(terms.values()) or all(truncs.values()):
            break
    end_x = _torso(env)[:, 0]
    rec: dict[str, Any] = {"episode": k, "length": steps, "end_reason": infos[PLAYERS[0]].get("end_reason")}
    for s in (0, 1):
        rec[f"outcome_{s}"] = infos[PLAYERS[s]].get("outcome")
        rec[f"torso_z_{s}"] = z_sum[s] / steps
        rec[f"dx_{s}"] = float(end_x[s] - start_x[s])
        if values:  # no step before contact (auto_contact): no value
            rec[f"value_start_{s}"] = pre_contact[s][0] if pre_contact[s] else float("nan")
            rec[f"value_pre_contact_{s}"] = float(np.mean(pre_contact[s])) if pre_contact[s] else float("nan")
    return rec


def _torso(env: Any) -> np.ndarray:
    """Torso (root) x, y, z of both agents, [2, 3]; NaN if the game does not expose them."""
    get = getattr(getattr(env, "unwrapped", env), "torso_xyz", None)
    if get is None:
        return np.full((2, 3), np.nan)
    return np.stack([np.asarray(get(i), dtype=float) for i in (0, 1)])


def run_job(job: Job, seed: int = 0, deterministic: bool = False, game_kwargs: dict[str, Any] | None = None,
            workers: int = 1) -> ChunkResult:
    """All episodes of one job, split over ``workers`` processes; records merged in episode order."""
    idx = list(range(job.episodes))
    chunks = [idx[i::workers] for i in range(workers) if idx[i::workers]]
    args = [(job, c, seed, deterministic, dict(game_kwargs or {})) for c in chunks]
    if workers <= 1:
        parts = [play_chunk(*a) for a in args]
    else:
        with ProcessPoolExecutor(len(chunks), mp_context=get_context("spawn")) as pool:
            parts = list(pool.map(play_chunk, *zip(*args)))
    return merge(parts)


def run_game(game: str, episodes: int, seed: int = 0, version: int = 1, deterministic: bool = False,
             game_kwargs: dict[str, Any] | None = None, workers: int = 1,
             physics: str = PHYSICS[0]) -> ChunkResult:
    """Zoo v``version`` vs v``version`` in ``game`` (see :func:`run_job`)."""
    return run_job(Job(game, version, episodes, physics), seed, deterministic, game_kwargs, workers)


def merge(parts: list[ChunkResult]) -> ChunkResult:
    """One result from chunk results (episodes sorted by index)."""
    eps = sorted((e for p in parts for e in p.episodes), key=lambda e: e["episode"])
    return ChunkResult(eps, sum(p.obs_sum for p in parts), sum(p.obs_steps for p in parts))


# ---------------------------------------------------------------- aggregation (pure)
def stored_stats(game: str, seat: int, version: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Stored observation mean and normaliser std (sqrt(max(var, 1e-2))) of the file playing ``seat``."""
    from bench.zoo.files import zoo_tensors
    from bench.zoo.resolve import require_zoo_file

    tensors, meta = zoo_tensors(require_zoo_file(entry_for(game, seat), version))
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


def outcome_rows(job: Job, res: ChunkResult) -> list[dict[str, Any]]:
    """Per seat: win/loss/tie rates with 95% intervals, length, torso height, x displacement and (Sumo) the
    value head's predictions at the start and averaged over the steps before first contact."""
    df = pd.DataFrame(res.episodes)
    n = len(df)
    rows = []
    for s in (0, 1):
        oc = df[f"outcome_{s}"]
        row: dict[str, Any] = {"game": job.game, "version": job.version, "physics": job.physics,
                               "swap_sides": job.swap_sides, "seat": s, "role": entry_for(job.game, s).role,
                               "start_side": ("+x" if (s == 0) == job.swap_sides else "-x") if job.game in SUMO
                               else "", "episodes": n}
        counts = count(oc)
        for result in OUTCOMES:
            rate, lo, hi = rate_interval(counts.of(result), n)
            row.update({result: rate, f"{result}_lo": lo, f"{result}_hi": hi})
        row.update({"mean_length": float(df["length"].mean()), "median_length": float(df["length"].median()),
                    "mean_torso_z": float(df[f"torso_z_{s}"].mean()), "mean_dx": float(df[f"dx_{s}"].mean())})
        for key in ("value_start", "value_pre_contact"):
            col = f"{key}_{s}"
            if col in df:
                row[key] = float(df[col].mean())
                row[f"{key}_se"] = float(df[col].std(ddof=1) / math.sqrt(n)) if n > 1 else float("nan")
        rows.append(row)
    return rows


def end_reasons(res: ChunkResult) -> dict[str, float]:
    """Share of episodes per end reason."""
    s = pd.Series([e["end_reason"] for e in res.episodes]).value_counts(normalize=True)
    return {str(k): float(v) for k, v in s.items()}


# ---------------------------------------------------------------- the measurement and its files
def plan(games_: list[str], episodes: int, other_episodes: int, versions: list[int] | None,
         physics: tuple[str, ...], swap_sides: bool) -> list[Job]:
    """The jobs of a fidelity run: per game, physics and version (v1 with ``episodes``, the others with
    ``other_episodes``; None = every version the game has), and for the Sumo games the same with the start
    sides swapped (SumoHumans)."""
    unknown = [g for g in games_ if g not in GAMES]
    if unknown:
        raise BenchError(f"no zoo agents for {', '.join(unknown)}; games with zoo agents: {', '.join(GAMES)}")
    if episodes < 1 or other_episodes < 1:
        raise BenchError("--episodes and --other-episodes must be at least 1")
    bad = set(physics) - set(PHYSICS)
    if bad or not physics:
        raise BenchError(f"--physics must be one of {', '.join(PHYSICS)} or both, got {', '.join(sorted(bad))}")
    jobs = []
    for g in games_:
        have = sorted(set.intersection(*(set(e.versions) for e in entries_for(g))))
        chosen = have if versions is None else [v for v in versions if v in have]
        for ph in physics:
            for v in chosen:
                job = Job(g, v, episodes if v == 1 else other_episodes, ph)
                jobs.append(job)
                if swap_sides and g in SWAP_GAMES:
                    jobs.append(replace(job, swap_sides=True))
    if not jobs:
        raise BenchError(f"none of the versions {versions} exists for {', '.join(games_)}")
    return jobs


def measure(games_: list[str], episodes: int, seed: int = 0, versions: list[int] | None = None,
            deterministic: bool = False, game_kwargs: dict[str, Any] | None = None, workers: int | None = None,
            physics: tuple[str, ...] = (PHYSICS[0],), other_episodes: int | None = None,
            swap_sides: bool = True) -> list[dict[str, Any]]:
    """Everything ``bench.zoo.fidelity_report.write_report`` needs: one section per job of :func:`plan`."""
    jobs = plan(games_, episodes, other_episodes or episodes, versions, physics, swap_sides)
    workers = workers or max(1, min(os.cpu_count() or 1, episodes))
    out = []
    for job in jobs:
        res = run_job(job, seed, deterministic, game_kwargs, workers)
        drift = None if job.swap_sides else obs_drift(job.game, res, job.version)
        out.append({"job": job, "outcomes": outcome_rows(job, res), "drift": drift,
                    "end_reasons": end_reasons(res)})
    return out
