"""Throughput of the MuJoCo games: env ``step()`` against the raw physics it wraps (``bench perf``).

For each game, in its default physics (named in the table title and the ``physics`` column of the result): env steps/s of ``step()`` with random actions; steps/s of bare ``mj_step`` x 5 on the same
compiled model, replaying the same actions from the same states (so both loops simulate exactly the same
trajectory and the ratio measures only the Python around the physics); their ratio (target >= 0.9); and the
aggregate env steps/s of ``processes`` processes stepping the game at once. Resets are not timed in either loop.

The two loops are timed in alternating windows (env, raw, env, raw, ...; ``WINDOWS`` of each, every window a
fresh episode stream over its own share of the steps) and the table reports medians: the ratio is the median
of the windows' ratios, so a neighbour's burst on a shared machine spoils one window, not the figure.
This is a benchmark, not a test: the numbers depend on the machine.
"""
from __future__ import annotations

import multiprocessing as mp
import time

import mujoco
import numpy as np
import pandas as pd

import games as game_registry
from bench.core.families import games_of

WARMUP_STEPS = 50
WINDOWS = 5
"""Alternating env / raw windows per game (each times ``steps // WINDOWS`` steps, at least one)."""


def _actions(env, steps: int, seed: int) -> list[dict[str, np.ndarray]]:
    """Pre-drawn uniform random actions, so action sampling is timed in neither loop."""
    rng = np.random.default_rng(seed)
    spaces = {p: env.action_space(p) for p in env.possible_agents}
    return [{p: rng.uniform(s.low, s.high).astype(np.float32) for p, s in spaces.items()} for _ in range(steps)]


def _time_env(env, actions: list[dict[str, np.ndarray]], seed: int) -> tuple[float, list[int]]:
    """Seconds spent in ``step()`` over ``actions``, and the steps after which an episode ended (reset there)."""
    env.reset(seed=seed)
    elapsed, resets = 0.0, []
    for k, a in enumerate(actions):
        t0 = time.perf_counter()
        env.step(a)
        elapsed += time.perf_counter() - t0
        if not env.agents:
            resets.append(k)
            env.reset()
    return elapsed, resets


def _time_raw(env, actions: list[dict[str, np.ndarray]], seed: int, resets: list[int]) -> float:
    """Seconds of bare ``mj_step(nstep=5)`` replaying the env run: same seed, same actions, same resets."""
    m, d = env.model, env.data
    slices = [ix.ctrl for ix in env.ix]
    players = env.possible_agents
    ends = set(resets)
    env.reset(seed=seed)
    elapsed = 0.0
    for k, a in enumerate(actions):
        t0 = time.perf_counter()
        d.ctrl[slices[0]] = a[players[0]]
        d.ctrl[slices[1]] = a[players[1]]
        mujoco.mj_step(m, d, nstep=5)
        elapsed += time.perf_counter() - t0
        if k in ends:
            env.reset()
    return elapsed


def _worker(game_id: str, steps: int, seed: int, barrier, queue) -> None:
    env = game_registry.make(game_id)
    actions = _actions(env, steps, seed)
    _time_env(env, actions[:WARMUP_STEPS], seed)
    barrier.wait()
    start = time.monotonic()
    _time_env(env, actions, seed)
    queue.put((start, time.monotonic()))


def _parallel_rate(game_id: str, steps: int, processes: int) -> float:
    """Aggregate env steps/s of ``processes`` processes started together (monotonic clock is system-wide)."""
    ctx = mp.get_context("spawn")
    barrier, queue = ctx.Barrier(processes), ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(game_id, steps, 1000 + i, barrier, queue)) for i in range(processes)]
    for p in procs:
        p.start()
    spans = [queue.get(timeout=600) for _ in procs]
    for p in procs:
        p.join()
    wall = max(e for _, e in spans) - min(s for s, _ in spans)
    return processes * steps / wall


def _mujoco_ids(selected: list[str] | None) -> list[str]:
    valid = games_of("mujoco")
    chosen = valid if not selected else list(selected)
    unknown = [g for g in chosen if g not in valid]
    if unknown:
        raise ValueError(f"not MuJoCo games: {', '.join(unknown)}; valid: {', '.join(valid)}")
    return chosen


def measure(game_id: str, steps: int = 2000, processes: int = 2, seed: int = 0) -> dict[str, float | int | str]:
    """One row of the table for ``game_id``: medians over :data:`WINDOWS` alternating env / raw windows."""
    env = game_registry.make(game_id)
    per = max(1, steps // WINDOWS)
    actions = _actions(env, per * WINDOWS, seed)
    _time_env(env, actions[:WARMUP_STEPS], seed)
    env_s, raw_s, ended = [], [], 0
    for w in range(WINDOWS):
        window, window_seed = actions[w * per:(w + 1) * per], seed + w
        e, resets = _time_env(env, window, window_seed)
        env_s.append(e)
        raw_s.append(_time_raw(env, window, window_seed, resets))
        ended += len(resets)
    env.close()
    row: dict[str, float | int | str] = {
        "game": game_id, "physics": str(getattr(env, "physics", "")), "steps": per * WINDOWS, "windows": WINDOWS,
        "episodes_ended": ended, "env_steps_per_s": per / float(np.median(env_s)),
        "raw_steps_per_s": per / float(np.median(raw_s)), "mj_step_per_s": 5 * per / float(np.median(raw_s)),
        "ratio": float(np.median([r / e for r, e in zip(raw_s, env_s)])),
    }
    row["processes"] = processes
    row["parallel_steps_per_s"] = _parallel_rate(game_id, steps, processes) if processes > 0 else float("nan")
    return row


def _cell(column: str, value: object) -> str:
    if column == "ratio":
        return f"{value:.2f}"
    return f"{value:,.0f}" if isinstance(value, float) else str(value)


def _print(df: pd.DataFrame) -> None:
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:  # rich is a dependency of the CLI; plain text keeps the module usable without it
        print(df.to_string(index=False, float_format=lambda v: f"{v:,.2f}"))
        return
    physics = ", ".join(sorted(set(df["physics"])))
    table = Table(title=f"MuJoCo games ({physics}): env step() against raw mj_step x 5, in env steps/s (medians "
                        f"of {WINDOWS} alternating windows)")
    cols = [("game", "game"), ("env_steps_per_s", "env/s"), ("raw_steps_per_s", "raw/s"), ("ratio", "ratio"),
            ("mj_step_per_s", "mj_step/s"), ("parallel_steps_per_s", "parallel/s"), ("processes", "procs")]
    for _, title in cols:
        table.add_column(title, justify="left" if title == "game" else "right", no_wrap=True)
    for _, r in df.iterrows():
        table.add_row(*(_cell(c, r[c]) for c, _ in cols))
    Console().print(table)


def perf(games: list[str] | None = None, steps: int = 2000, processes: int = 2) -> pd.DataFrame:
    """Measure and print the throughput of the MuJoCo games (all four when ``games`` is None).

    ``steps``: env steps timed per loop; ``processes``: how many processes run the game at once for the
    aggregate figure (0 skips it). Returns one row per game.
    """
    df = pd.DataFrame([measure(gid, steps=steps, processes=processes) for gid in _mujoco_ids(games)])
    _print(df)
    return df


if __name__ == "__main__":
    perf()
