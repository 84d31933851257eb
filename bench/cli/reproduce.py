"""``bench reproduce``: a whole suite (training grid, K sweep, attacks, cross-play, report) in one command."""
from __future__ import annotations

import time
from typing import Optional

import typer

from bench.cli.display import console, progress_bar
from bench.cli.options import executor_choices
from bench.core.families import PRESETS
from bench.core.errors import BenchError
from bench.core.store import default_root


def reproduce(
    suite: str = typer.Option("euclidean", help="euclidean | mujoco (defenses, attacks, cross-play, report)"),
    preset: str = typer.Option("small", help="smoke | small | paper"),
    seeds: Optional[int] = typer.Option(None, help="seeds per game x defense (default: 5 euclidean, 2 mujoco)"),
    sweep_seeds: int = typer.Option(3, help="seeds per K in the pool-size sweep"),
    attack_seeds: int = typer.Option(2, help="PPO attack seeds per victim"),
    workers: int = typer.Option(2, help="worker processes of the process executor"),
    executor: str = typer.Option("process", help=f"where whole runs and attacks go: {executor_choices()} (a local "
                                 "Ray, or the cluster RAY_ADDRESS names)"),
    game: list[str] = typer.Option([], help="restrict to these games (default: all of the suite)"),
    defense: list[str] = typer.Option([], help="restrict to these defenses (default: every registered one)"),
) -> None:
    """Run a whole suite: training grid, K sweep, attacks, report."""
    from bench.machine import describe as describe_machine
    from bench.reproduce.plan import SUITE_SEEDS, Plan
    from bench.reproduce.suites import reproduce as do_reproduce

    seeds = seeds if seeds is not None else SUITE_SEEDS.get(suite, 5)
    for name, value, least in (("seeds", seeds, 1), ("sweep-seeds", sweep_seeds, 0),
                               ("attack-seeds", attack_seeds, 0), ("workers", workers, 1)):
        if value < least:
            raise BenchError(f"--{name} must be >= {least}, got {value}")
    if preset not in PRESETS:
        raise BenchError(f"unknown preset {preset!r}; valid: {', '.join(PRESETS)}")
    plan = Plan(preset=preset, seeds=seeds, sweep_seeds=sweep_seeds, attack_seeds=attack_seeds, workers=workers,
                executor=executor, games=tuple(game), defenses=tuple(defense))
    tic = time.perf_counter()
    with progress_bar() as progress:
        out = do_reproduce(suite, plan, default_root(), progress)  # failures are printed as they happen
    played = (f", {out['pairings_played']} cross-play pairings played ({out['pairings_stored']} stored), "
              f"{out['eval_s']:.0f} s" if "eval_s" in out else "")
    console.print(f"{out['runs']} runs, {out['attacks']} attacks; training {out['train_s']:.0f} s, attacks "
                  f"{out['attack_s']:.0f} s{played}; total wall time {time.perf_counter() - tic:.0f} s "
                  f"{describe_machine(out['machine'])}")
    if out["errors"]:
        raise BenchError(f"{len(out['errors'])} jobs failed (completed ones are kept; rerun to retry)")
