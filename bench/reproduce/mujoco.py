"""``bench reproduce --suite mujoco``: every defense on the MuJoCo games, attacks on their victims, cross-play
and the report, with a display of what is done and what is left.

Six phases, each resumable because each job is (a finished run, attack, transfer, cell or pairing is read back; a
partial run or attack continues from its checkpoint): training (game x defense x seed), attacks (each run's
default victim seat, Gleave et al.'s, x attack seeds, the family's default attack), transfer (every imported
published adversary against each run's victim, ``bench.adversaries.transfer``), literature (the positive control
of the imported retrained victims of these games, ``bench.literature.phase``, in the runs' action mode),
cross-play (``bench.evaluate.crossplay``, the preset's battles per defense pair) and ``bench report``. Before
each phase a line says how many of its jobs are already stored; a failing job is printed and the others go
on. The reproduction's command, commit, counts and wall seconds per phase (``literature_s`` among them) are
written to ``results/reproduce/mujoco-<preset>.json`` (read by the HTML report).
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from attacks.base import AttackConfig
from bench.core.errors import BenchError
from bench.core.exec.executors import Executor, make_executor
from bench.core.families import FAMILIES, attack_defaults, games_of
from bench.core.store import source_revision, write_json
from bench.jobs.attack import AttackJob, attack_job
from bench.jobs.targets import victim_ref
from bench.jobs.training import TrainingJob, train_job
from bench.machine import load_average, machine_record
from bench.reproduce.plan import chosen_defenses
from bench.reproduce.plan import command as reproduce_command


def mujoco_games(selected: tuple[str, ...]) -> list[str]:
    """The MuJoCo game ids, or the ``selected`` ones (each must be one)."""
    ids = games_of("mujoco")
    unknown = set(selected) - set(ids)
    if unknown:
        raise BenchError(f"not games of this suite: {', '.join(sorted(unknown))}; valid: {', '.join(ids)}")
    return [g for g in ids if not selected or g in selected]


def training_jobs(plan: Any, root: Path) -> list[TrainingJob]:
    """Every game x chosen defense (all by default) x seed, at the plan's preset."""
    return [TrainingJob(g, d, s, plan.preset, {}, root) for g in mujoco_games(plan.games) for d in chosen_defenses(plan)
            for s in range(plan.seeds)]


def attack_jobs(plan: Any, run_ids: list[str], root: Path) -> list[AttackJob]:
    """The family's default attack on each run's default victim seat (``player`` None), ``attack_seeds`` seeds."""
    base = attack_defaults(plan.preset, "mujoco")
    attack = FAMILIES["mujoco"].default_attack
    victims = [victim_ref(rid, None, None, root=root) for rid in run_ids]
    return [AttackJob(v, attack, AttackConfig(**base, seed=s), root) for v in victims for s in range(plan.attack_seeds)]



def eval_modes(jobs: list[TrainingJob]) -> dict[str, str]:
    """Game -> the action mode its runs evaluate in (their learner's ``eval_deterministic``), in game order."""
    from bench.adversaries.transfer import MEAN, SAMPLED

    modes: dict[str, str] = {}
    for job in jobs:
        if job.game not in modes:
            modes[job.game] = MEAN if job.config().learner.eval_deterministic else SAMPLED
    return modes


def _status(progress: Any, label: str, total: int, done: int) -> None:
    if progress is not None:
        progress.console.print(f"[bold]{label}[/bold]: {total} jobs, {done} already stored, {total - done} to run")


def _crossplay(executor: Executor, plan: Any, game_ids: list[str], root: Path, progress: Any
               ) -> tuple[int, int, list[str]]:
    """Cross-play on every game with finished runs; (pairings played, pairings stored, errors)."""
    from bench.evaluate.crossplay import evaluate

    played = reused = 0
    errors: list[str] = []
    for game in game_ids:
        task = progress.add_task(f"cross-play {game}", total=None) if progress else None

        def on_plan(total: int, left: int, game: str = game, task: Any = task) -> None:
            _status(progress, f"cross-play {game}", total, total - left)
            if progress:
                progress.update(task, total=left)

        def on_done(pairing: Any, data: Any, error: str | None, task: Any = task) -> None:
            if progress:
                if error:
                    progress.console.print(f"[red]failed:[/red] {pairing.name}: {error}")
                progress.advance(task)

        try:
            out = evaluate(game, plan.preset, None, executor, root, on_plan=on_plan, on_done=on_done)
        except BenchError as err:  # e.g. every run of the game failed: say so, go on with the others
            errors.append(f"cross-play {game}: {err}")
            continue
        played, reused = played + out.played, reused + out.reused
        errors += out.errors
    return played, reused, errors


def _transfer(executor: Executor, run_ids: list[str], plan: Any, root: Path, progress: Any, run_phase: Any) -> Any:
    """The published adversaries against every finished run's victim (``bench.adversaries.transfer``); where
    none are imported, one line says so and the phase is empty."""
    from bench.adversaries.transfer import transfer_job, transfer_jobs

    jobs = transfer_jobs(run_ids, plan.preset, root)
    if not jobs and progress is not None:
        progress.console.print("transfer: no published adversaries imported for these games (bench adversaries "
                               "import PATH); skipped")
    _status(progress, "transfer (published adversaries)", len(jobs), 0)
    return run_phase(executor, transfer_job, jobs, "transfer (published adversaries)", progress)


def _literature(executor: Executor, modes: dict[str, str], plan: Any, root: Path, progress: Any,
                run_phase: Any) -> Any:
    """The positive control of the imported retrained victims of these games (``bench.literature.phase``);
    where none can play, one line says so and the phase is empty."""
    from bench.literature.phase import control_job, control_jobs, skipped_line

    jobs = control_jobs(modes, plan.preset, root)
    if not jobs and progress is not None:
        progress.console.print(skipped_line())
    _status(progress, "literature (positive control)", len(jobs), sum(job.done() for (job,) in jobs))
    return run_phase(executor, control_job, jobs, "literature (positive control)", progress)


def reproduce_mujoco(plan: Any, root: Path, progress: Any = None, run_phase: Any = None) -> dict[str, Any]:
    """Train, attack, cross-play and report the MuJoCo suite under ``root``; the counts, errors and seconds of
    each phase."""
    from bench.report.build import build_report

    tic, load_at_start = time.perf_counter(), load_average()
    game_ids = mujoco_games(plan.games)
    jobs = training_jobs(plan, root)
    jobs[0].config()  # a bad preset or override fails before any work
    seconds: dict[str, float] = {}
    with make_executor(plan.executor, plan.workers) as executor:
        _status(progress, "training runs", len(jobs), sum(j.done() for j in jobs))
        trained = run_phase(executor, train_job, [job.args() for job in jobs], "training runs", progress)
        seconds["train_s"] = time.perf_counter() - tic
        done = [rid for rid, _ in trained.values]
        ajobs = attack_jobs(plan, done, root)
        _status(progress, "attacks", len(ajobs), sum(j.done() for j in ajobs))
        attacked = run_phase(executor, attack_job, [job.args() for job in ajobs], "attacks", progress)
        seconds["attack_s"] = time.perf_counter() - tic - seconds["train_s"]
        transferred = _transfer(executor, done, plan, root, progress, run_phase)
        seconds["transfer_s"] = time.perf_counter() - tic - seconds["train_s"] - seconds["attack_s"]
        literature = _literature(executor, eval_modes(jobs), plan, root, progress, run_phase)
        seconds["literature_s"] = time.perf_counter() - tic - sum(seconds.values())
        played, reused, eval_errors = _crossplay(executor, plan, game_ids, root, progress)
        seconds["eval_s"] = time.perf_counter() - tic - sum(seconds.values())
    errors = trained.errors + attacked.errors + transferred.errors + literature.errors + eval_errors
    record = {"suite": "mujoco", "preset": plan.preset, "games": game_ids, "seeds": plan.seeds,
              "attack_seeds": plan.attack_seeds, "defenses": chosen_defenses(plan), "runs": len(trained.values),
              "attacks": len(attacked.values), "transfers": len(transferred.values),
              "literature_cells": sum(v["played"] + v["kept"] for v in literature.values), "pairings_played": played,
              "pairings_stored": reused,
              "errors": errors, **seconds, "wall_s": time.perf_counter() - tic, "command": command(plan),
              "machine": machine_record(load_at_start), **source_revision()}
    path = Path(root) / "reproduce" / f"mujoco-{plan.preset}.json"
    write_json(path, record)  # before the report, so the page shows it (wall_s: up to the report)
    written = build_report(root) if trained.values else []
    record["report_s"] = time.perf_counter() - tic - record["wall_s"]
    record["machine"] = machine_record(load_at_start)
    write_json(path, record)
    return {**record, "total_s": time.perf_counter() - tic, "report": [str(p) for p in written]}


def command(plan: Any) -> str:
    """The command line that runs this reproduction again."""
    return reproduce_command(plan, "mujoco")
