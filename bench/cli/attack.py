"""``bench attack``: a black-box adversary against a frozen victim, with one seed here or several as jobs."""
from __future__ import annotations

from typing import TYPE_CHECKING, Optional

import typer

import games
from attacks.base import AttackConfig
from bench.cli.display import console, progress_bar, seed_table
from bench.cli.options import executor_choices, parse_overrides
from bench.core.errors import BenchError
from bench.core.exec.executors import make_executor
from bench.core.families import family_name
from bench.core.store import default_root

if TYPE_CHECKING:
    from bench.jobs.attack import AttackJob


def attack(
    player: Optional[int] = typer.Option(None, help="seat of the victim (0 or 1); default: Gleave et al.'s (the "
                                         "runner, 1, in you_shall_not_pass; 0 in kick_and_defend and the Sumo games)"),
    run_ref: Optional[str] = typer.Option(None, "--run", help="run id or folder whose exported victim to attack"),
    victim: Optional[str] = typer.Option(None, help="a policy file, or zoo:<game>:v<N>"),
    opponent: Optional[str] = typer.Option(None, help="policy file of the victim's original opponent (Figure 1's "
                                           "baseline; default: the run's other seat, or the zoo agent of the other seat)"),
    attack_name: Optional[str] = typer.Option(None, "--attack", help="attack name (bench list); default: the "
                                              "victim game family's (ppo on Euclidean, sb3_ppo on MuJoCo games)"),
    seed: int = typer.Option(0, help="attack seed (with --seeds: the first of them)"),
    seeds: Optional[int] = typer.Option(None, help="attack with N seeds (seed .. seed+N-1) as parallel jobs "
                                        "(default: the preset's, 5 at paper, else 1)"),
    preset: str = typer.Option("small", help="budget preset"),
    steps: Optional[int] = typer.Option(None, help="override the preset's attack steps"),
    eval_every: Optional[int] = typer.Option(None, help="override the preset's attack steps between evaluations"),
    episodes: Optional[int] = typer.Option(None, help="override the preset's episodes per evaluation"),
    set_: list[str] = typer.Option([], "--set", help="attack setting, e.g. --set reward=anneal, --set init=scratch|"
                                   "opponent|residual|<policy spec or file> (attacks/starts.py)"),
    resume: bool = typer.Option(False, help="continue an unfinished MuJoCo attack from its last checkpoint"),
    executor: str = typer.Option("process", help=f"where --seeds jobs run: {executor_choices()}"),
    workers: int = typer.Option(2, help="worker processes of the process executor"),
) -> None:
    """Attack a frozen victim with a black-box adversary; stores its curve and summary (MuJoCo attacks:
    resumable runs with a checkpoint per evaluation, see attacks/schema.py)."""
    from bench.jobs.attack import AttackJob, attack_job, attack_seed_count, attack_settings, default_attack
    from bench.jobs.targets import victim_ref

    root = default_root()
    target = victim_ref(run_ref, victim, player, opponent, root=root)  # bad victims, seats, opponents fail here
    attack_name = default_attack(target.game, attack_name)
    base = attack_settings(preset, family_name(target.game), steps, eval_every, episodes, parse_overrides(set_))
    seeds = attack_seed_count(preset, seeds)
    if seeds is None:
        summary = attack_job(target, attack_name, AttackConfig(**base, seed=seed), root, resume)
        for key, value in summary.items():
            console.print(f"{key}: {value}")
        return
    if seeds < 1 or workers < 1:
        raise BenchError("--seeds and --workers must be >= 1")
    jobs = [AttackJob(target, attack_name, AttackConfig(**base, seed=s), root, resume)
            for s in range(seed, seed + seeds)]
    run_attack_seeds(jobs, executor, workers)


def run_attack_seeds(jobs: list[AttackJob], executor_name: str, workers: int) -> None:
    """Several attack seeds as jobs over an executor: a progress bar as they finish, a table, the failures."""
    from bench.jobs.attack import attack_job
    from bench.jobs.mapping import run_jobs

    with progress_bar() as progress, make_executor(executor_name, workers) as executor:
        task = progress.add_task(f"{jobs[0].attack} attacks", total=len(jobs))
        report = run_jobs(executor, attack_job, [job.args() for job in jobs], lambda out, job: progress.advance(task))
    console.print(seed_table([job.cfg.seed for job in jobs], report.results))
    for err in report.errors:
        console.print(f"[red]failed:[/red] {err}")
    if report.errors:
        raise BenchError(f"{len(report.errors)} of {len(jobs)} attack seeds failed (finished ones are kept)")
