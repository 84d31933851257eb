"""``bench perf --defense-costs``: what a defense pays around the physics, as ratios measured in one run.

1. Raw ``env.step`` of the game (pre-drawn random actions, ``bench.perf``), in the run config's game kwargs:
   the baseline of rows 2 and 3.
2. Training: env steps/s of one pool-member update through the learner (the frozen-opponent wrapper, SB3's
   rollout and its PPO epochs), against row 1. No target: the gradient steps are part of the price.
3. Payoff estimation: env steps/s of ``learner.play`` (one payoff cell), against row 1 (target >= 0.8).
4. Evaluation samples of an MM-FATROL minimax iteration against a full one, read from a short run's
   ``metrics.csv`` (target about 2/K; the loop re-estimates one row and one column, so 1/K for fixed-length
   episodes).
5. A PATROL iteration with the process executor (2 workers) against serial (target >= 1.6 on 2 cores), timed as
   ``bench perf --executors`` times its Ray row (``bench.perf_ray.patrol_iteration_s``).

Each learner call is made once untimed first (imports, torch's first graph, the zoo start's files). Every run
writes to an empty store in a temporary folder. The machine's load average is printed beside the ratios,
because a shared machine's neighbours change every number. A benchmark, not a test.
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import games as game_registry
from bench.core.config import RunConfig
from bench.core.errors import BenchError
from bench.core.schedule import FULL, MINIMAX, update_kind
from bench.core.store import Run, run_path
from bench.perf import _actions, _time_env
from bench.perf_ray import patrol_iteration_s, results_in

DEFAULT_GAME = "sumo_ants"
TARGETS = {"payoff": 0.8, "executor": 1.6}
MINIMAX_RUN = {"defense.window": 2, "defense.acceleration": 1, "max_iterations": 4, "stop_rule": "budget"}
"""Windows of c = 2 with a = 1: iterations 0-2 are full updates and iteration 3 a minimax one (window 0 is
pure PATROL, and c = 1 would make every iteration full), so 4 iterations hold both kinds past iteration 0."""


def _check_game(game: str) -> None:
    """A MuJoCo game, or a one-line BenchError naming the valid ones."""
    try:
        family = game_registry.spec(game).family
    except game_registry.UnknownGameError as err:
        raise BenchError(str(err)) from None
    if family != "mujoco":
        valid = sorted(g for g, s in game_registry.all_specs().items() if s.family == "mujoco")
        raise BenchError(f"--defense-costs measures MuJoCo games; {game!r} is {family}; valid: {', '.join(valid)}")


def raw_steps_per_s(cfg: RunConfig, steps: int) -> float:
    """Env steps/s of bare ``env.step`` in the run's game kwargs (the same episodes the learner plays)."""
    env = game_registry.make(cfg.game, **cfg.game_kwargs)
    try:
        actions = _actions(env, steps, cfg.seed)
        _time_env(env, actions[: min(50, steps)], cfg.seed)  # warm-up, as bench.perf
        elapsed, _ = _time_env(env, actions, cfg.seed)
    finally:
        env.close()
    return steps / elapsed


def learner_steps_per_s(cfg: RunConfig) -> tuple[float, float]:
    """Env steps/s of one ``train`` call (player 0's member against a fresh player-1 member, the run's budget
    per update) and of one ``play`` call (the run's episodes per cell); each is called once untimed first."""
    from bench.core.learners import make_learner

    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner)
    try:
        p0, p1 = learner.new_policy(0, 11), learner.new_policy(1, 12)
        budget = cfg.defense_cfg.updates_per_iteration
        learner.train(p0, p1, 0, budget, 1)
        tic = time.perf_counter()
        _, stats = learner.train(p0, p1, 0, budget, 2)
        train = stats.samples / (time.perf_counter() - tic)
        learner.play(p0, p1, cfg.eval_episodes, 1)
        tic = time.perf_counter()
        res = learner.play(p0, p1, cfg.eval_episodes, 2)
        play = res.samples / (time.perf_counter() - tic)
    finally:
        learner.close()
    return train, play


def per_iteration_eval_samples(metrics: Any) -> dict[str, float]:
    """Mean eval samples of one iteration per update kind; ``eval_samples`` is cumulative, and iteration 0
    (which also estimates the initial matrix) is left out."""
    spent = np.diff(metrics["eval_samples"].to_numpy(), prepend=0)
    later = metrics["iteration"].to_numpy() > 0
    kinds = metrics["kind"].to_numpy()
    return {kind: float(spent[later & (kinds == kind)].mean()) for kind in (FULL, MINIMAX)
            if (later & (kinds == kind)).any()}


def minimax_eval_samples(game: str, preset: str, root: Path) -> tuple[dict[str, float], int]:
    """Per-kind eval samples of a short MM-FATROL run (``MINIMAX_RUN``) and its pool size K."""
    from bench.jobs import build_config, train

    cfg = build_config(game, "mmfatrol", 0, preset, MINIMAX_RUN)
    d = cfg.defense_cfg
    kinds = {update_kind(t, d.window, d.acceleration, d.speed_limit) for t in range(1, cfg.max_iterations)}
    if kinds != {FULL, MINIMAX}:  # a schedule change must not silently leave a kind out
        raise RuntimeError(f"the minimax-cost run has update kinds {sorted(kinds)} after iteration 0")
    with results_in(root):
        rid, _ = train(cfg)
        means = per_iteration_eval_samples(Run(run_path(rid)).metrics())
    return means, d.pool_size


def perf_defense(game: str | None, quick: bool, console: Any) -> list[dict[str, Any]]:
    """Measure the five rows (four of them ratios) and print them; returns the rows."""
    from rich.table import Table

    from bench.jobs import build_config

    game = game or DEFAULT_GAME
    _check_game(game)
    preset = "smoke" if quick else "small"
    cfg = build_config(game, "patrol", 0, preset, {})
    cpus = os.cpu_count()
    load_before = os.getloadavg()
    raw = raw_steps_per_s(cfg, 300 if quick else 2000)
    train_rate, play_rate = learner_steps_per_s(cfg)
    with tempfile.TemporaryDirectory(prefix="bench-perf-defense-") as tmp:
        root = Path(tmp)
        means, k = minimax_eval_samples(game, preset, root / "mmfatrol")
        serial = patrol_iteration_s(game, preset, "serial", root / "serial")
        process = patrol_iteration_s(game, preset, "process", root / "process")
    rows: list[dict[str, Any]] = [
        {"measurement": "raw env.step", "value": raw, "unit": "steps/s", "baseline": None, "ratio": None,
         "target": ""},
        {"measurement": "training (learner.train)", "value": train_rate, "unit": "steps/s", "baseline": raw,
         "ratio": train_rate / raw, "target": "none (PPO epochs included)"},
        {"measurement": "payoff estimation (learner.play)", "value": play_rate, "unit": "steps/s", "baseline": raw,
         "ratio": play_rate / raw, "target": f">= {TARGETS['payoff']:.2f}"},
        {"measurement": "eval samples, minimax / full iteration", "value": means[MINIMAX], "unit": "samples",
         "baseline": means[FULL], "ratio": means[MINIMAX] / means[FULL],
         "target": f"~ 2/K = {2 / k:.2f} (loop: 1/K = {1 / k:.2f})"},
        {"measurement": "PATROL iteration, process (2) / serial", "value": process, "unit": "s", "baseline": serial,
         "ratio": serial / process, "target": f">= {TARGETS['executor']:.2f}"},
    ]
    table = Table("measurement", "value", "baseline", "ratio", "target",
                  title=f"Defense costs on {game} at the {preset} preset (K = {k})")
    for row in rows:
        table.add_row(row["measurement"], _fmt(row["value"], row["unit"]), _fmt(row["baseline"], row["unit"]),
                      "" if row["ratio"] is None else f"{row['ratio']:.2f}", row["target"])
    console.print(table)
    console.print(f"Eval samples: a minimax iteration re-estimates one row after player 0's update and one column "
                  f"after player 1's (2K cells), a full one two K x K matrices (2K^2 cells): 1/K in samples for "
                  f"fixed-length episodes; MuJoCo episodes end early, so the measured ratio is near 1/K, not exactly. "
                  f"Ratios of rows 2-3 are rate / raw rate, row 5 serial s / process s (above 1: faster).")
    console.print(f"{cpus} CPUs; load average {load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} after "
                  "(other processes on the machine slow either side)" + ("; --quick: smoke budgets" if quick else ""))
    return rows


def _fmt(value: float | None, unit: str) -> str:
    if value is None:
        return ""
    if unit == "s":
        return f"{value:.2f} s"
    return f"{value:,.0f} {unit}"
