"""``bench perf --executors``: what Ray buys on this machine, as ratios measured in one run.

1. A PATROL iteration on a MuJoCo game at the ``small`` preset (K = 4: 8 policy updates and 32 payoff cells of
   4 episodes), serial against Ray. Each run trains 2 iterations and the second is timed (``timings.csv``), so
   the one-off costs (Ray workers importing torch and SB3, the first payoff matrix) are left out.
2. The Euclidean ``small`` reproduction (training grid, K sweep, attacks, report) on a subset of games, local
   processes against Ray, end to end as a user runs it: Ray's start-up is inside the Ray time.

Ratios are baseline seconds / Ray seconds (above 1: Ray is faster). The machine's load average is printed
beside them, because a shared machine's neighbours change every number. A benchmark, not a test.
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

import games as game_registry
from bench.core.errors import BenchError
from bench.core.exec.ray import import_ray
from bench.core.store import Run, run_path

MUJOCO_DEFAULT = "you_shall_not_pass"
EUCLIDEAN_DEFAULT = ("euclidean_1", "euclidean_2")
TARGETS = {"mujoco": 1.6, "euclidean": 1 / 1.2}


def patrol_iteration_s(game: str, preset: str, executor: str, root: Path) -> float:
    """Wall seconds of PATROL's second iteration on ``game`` with ``executor``, stored under ``root`` (each
    measurement starts from an empty store)."""
    from bench.jobs.training import build_config, train

    rid, _ = train(build_config(game, "patrol", 0, preset, {"max_iterations": 2, "stop_rule": "budget",
                                                            "executor": executor}), root)
    wall = Run(run_path(root, rid)).timings()["wall_s"].tolist()
    return float(wall[1] - wall[0])


def reproduction_s(games: tuple[str, ...], preset: str, executor: str, root: Path, quick: bool) -> float:
    """Wall seconds of ``bench reproduce`` on ``games`` with ``executor``, stored under ``root``."""
    from bench.reproduce.plan import Plan
    from bench.reproduce.suites import reproduce

    plan = Plan(preset=preset, executor=executor, games=games,
                **({"seeds": 1, "sweep_seeds": 1, "attack_seeds": 1} if quick else {}))
    tic = time.perf_counter()
    out = reproduce("euclidean", plan, root)
    elapsed = time.perf_counter() - tic
    if out["errors"]:
        raise RuntimeError(f"reproduction with {executor} had failures: {out['errors'][:3]}")
    return elapsed


def _split(game_ids: list[str] | None) -> tuple[str, tuple[str, ...]]:
    if not game_ids:
        return MUJOCO_DEFAULT, EUCLIDEAN_DEFAULT
    try:
        families = {g: game_registry.spec(g).family for g in game_ids}
    except game_registry.UnknownGameError as err:
        raise BenchError(str(err)) from None
    mujoco = [g for g, f in families.items() if f == "mujoco"]
    euclid = tuple(g for g, f in families.items() if f == "euclidean")
    return (mujoco[0] if mujoco else MUJOCO_DEFAULT), (euclid or EUCLIDEAN_DEFAULT)


def perf_executors(game_ids: list[str] | None, quick: bool, console: Any) -> list[dict[str, Any]]:
    """Measure both ratios and print them; returns the rows."""
    from rich.table import Table

    ray = import_ray()
    mujoco, euclid = _split(game_ids)
    preset = "smoke" if quick else "small"
    cpus = os.cpu_count()
    load_before = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-perf-ray-") as tmp:
        root = Path(tmp)
        base = reproduction_s(euclid, preset, "process", root / "process", quick)
        on_ray = reproduction_s(euclid, preset, "ray", root / "ray", quick)  # starts and stops a local Ray
        rows.append({"measurement": f"Euclidean {preset} reproduction ({', '.join(euclid)})", "baseline": "process",
                     "baseline_s": base, "ray_s": on_ray, "target": f">= {TARGETS['euclidean']:.2f}"})
        ray.init(include_dashboard=False, logging_level="ERROR")  # kept up: the iteration is timed warm
        try:
            base = patrol_iteration_s(mujoco, preset, "serial", root / "serial")
            on_ray = patrol_iteration_s(mujoco, preset, "ray", root / "ray-mujoco")
        finally:
            ray.shutdown()
        rows.append({"measurement": f"PATROL iteration, {mujoco} {preset}", "baseline": "serial",
                     "baseline_s": base, "ray_s": on_ray, "target": f">= {TARGETS['mujoco']:.2f}"})
    table = Table("measurement", "baseline", "baseline s", "ray s", "ratio (baseline / ray)", "target")
    for row in rows:
        row["ratio"] = row["baseline_s"] / row["ray_s"]
        table.add_row(row["measurement"], row["baseline"], f"{row['baseline_s']:.1f}", f"{row['ray_s']:.1f}",
                      f"{row['ratio']:.2f}", row["target"])
    console.print(table)
    console.print(f"{cpus} CPUs; load average {load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} after "
                  "(other processes on the machine slow either side)" + ("; --quick: smoke budgets" if quick else ""))
    return rows
