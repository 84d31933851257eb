"""``bench reproduce --suite euclidean``: every game x defense x seed, the K sweep, the attacks, the report
(the plan and the phase runner both suites share: ``bench.reproduce.plan``).

Runs are idempotent (a finished run is read back, a partial one resumed), so an interrupted reproduction
is continued by running the same command again; a failing job is reported and the others go on. Whole jobs
(runs, then attacks) go over one executor: local processes by default, or Ray (``executor="ray"``), where
workers return their files and this process writes the run store. The command, commit, counts, wall seconds per
phase and the machine (CPU model, CPUs, load average at start and end: ``bench.machine``) are written to
``results/reproduce/euclidean-<preset>.json`` and printed beside the wall time.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from attacks.base import AttackConfig
from bench.core.errors import BenchError
from bench.core.exec.executors import make_executor
from bench.core.families import attack_defaults, games_of
from bench.core.store import source_revision, write_json
from bench.jobs.attack import AttackJob, attack_job
from bench.jobs.targets import victim_ref
from bench.jobs.training import TrainingJob, run_id, train_job
from bench.machine import load_average, machine_record
from bench.reproduce.plan import Plan, chosen_defenses, command, run_phase


def training_jobs(plan: Plan, root: Path) -> list[TrainingJob]:
    """The main grid (K = 4, no overrides) and the K sweep."""
    ids = games_of("euclidean")
    unknown = set(plan.games) - set(ids)
    if unknown:
        raise BenchError(f"not games of this suite: {', '.join(sorted(unknown))}; valid: {', '.join(ids)}")
    ids = [g for g in ids if not plan.games or g in plan.games]
    defenses = chosen_defenses(plan)
    main = [TrainingJob(g, d, s, plan.preset, {}, root) for g in ids for d in defenses for s in range(plan.seeds)]
    sweep = [TrainingJob(g, d, s, plan.preset, {"defense.pool_size": k}, root) for g in ids
             for d in ("patrol", "mmfatrol") if d in defenses for k in plan.sweep_ks for s in range(plan.sweep_seeds)]
    return main + sweep


def attack_jobs(plan: Plan, run_ids: list[str], root: Path) -> list[AttackJob]:
    """Best response (exact, once) and PPO (several seeds) on both victims of every main-grid run."""
    base = attack_defaults(plan.preset, "euclidean")
    jobs = []
    for rid in run_ids:
        for player in (0, 1):
            victim = victim_ref(rid, None, player, root=root)
            jobs.append(AttackJob(victim, "best_response", AttackConfig(**base, seed=0), root))
            jobs += [AttackJob(victim, "ppo", AttackConfig(**base, seed=s), root) for s in range(plan.attack_seeds)]
    return jobs


def reproduce_euclidean(plan: Plan, root: Path, progress: Any = None) -> dict[str, Any]:
    """Train, attack and report under ``root``; returns the counts, errors, wall seconds of each phase and the
    machine."""
    from bench.report.build import build_report

    suite = "euclidean"
    tic, load_at_start = time.perf_counter(), load_average()
    jobs = training_jobs(plan, root)
    for job in jobs[:1]:
        job.config()  # fail fast on a bad preset
    with make_executor(plan.executor, plan.workers) as executor:
        trained = run_phase(executor, train_job, [job.args() for job in jobs], "training runs", progress)
        t_train = time.perf_counter() - tic
        main_ids = [run_id(job.config()) for job in jobs if not job.overrides]
        done = {rid for rid, _ in trained.values}
        ajobs = attack_jobs(plan, [r for r in main_ids if r in done], root)
        attacks = run_phase(executor, attack_job, [job.args() for job in ajobs], "attacks", progress)
    t_attack = time.perf_counter() - tic - t_train
    record = {"suite": suite, "preset": plan.preset, "games": sorted({job.game for job in jobs}), "seeds": plan.seeds,
              "sweep_ks": list(plan.sweep_ks), "sweep_seeds": plan.sweep_seeds, "attack_seeds": plan.attack_seeds,
              "defenses": chosen_defenses(plan), "workers": plan.workers, "executor": plan.executor,
              "runs": len(trained.values), "attacks": len(attacks.values), "errors": trained.errors + attacks.errors,
              "train_s": t_train, "attack_s": t_attack, "wall_s": time.perf_counter() - tic,
              "machine": machine_record(load_at_start), "command": command(plan, suite), **source_revision()}
    path = Path(root) / "reproduce" / f"{suite}-{plan.preset}.json"
    write_json(path, record)
    written = build_report(root)
    record["report_s"] = time.perf_counter() - tic - record["wall_s"]
    record["machine"] = machine_record(load_at_start)  # the load average once the report is written too
    write_json(path, record)
    return {**record, "total_s": time.perf_counter() - tic, "report": [str(p) for p in written]}
