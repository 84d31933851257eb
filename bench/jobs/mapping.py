"""Mapping jobs over an executor: ``run_jobs`` runs plain module-level job functions of plain arguments on any
executor. On an executor whose workers do not share the driver's files (Ray) each job also names the files it
needs and runs in a sandbox, and the driver writes the run store (``bench.core.exec.sandbox``): a job whose one
argument is a dataclass with ``shipping()`` declares them itself (``bench.adversaries.transfer.TransferJob``);
the training and attack jobs of this layer are listed in ``JOB_FILES``.
A job's results root is one of its arguments, never the environment: in a sandbox it becomes the sandbox's own."""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Sequence

from bench.core.errors import BenchError
from bench.core.exec.executors import Executor, Outcome, one_line
from bench.core.exec.sandbox import SANDBOX_ROOT, apply, pack, sandboxed
from bench.core.families import family
from bench.core.game_learner import make_learner
from bench.core.store import open_run, run_path
from bench.jobs.attack import AttackJob, attack_folder, attack_job
from bench.jobs.targets import RUN, VictimRef
from bench.jobs.training import TrainingJob, run_id, train_job
from defenses import DEFENSES


Mounts = dict[str, Path]


@dataclass(frozen=True)
class Shipping:
    """How a job travels to a worker without the driver's files: its arguments as the worker sees them (its
    root replaced by ``SANDBOX_ROOT``), the driver files it reads or writes, the CPUs it asks, and the driver's
    results root its other files go to (None: it may write only inside its mounts)."""

    args: tuple
    mounts: Mounts
    cpus: int = 1
    root: Path | None = None


def train_files(job: tuple) -> Shipping:
    """A training job needs its run folder (a partial run resumes, a finished one is read back) and asks the
    CPUs its learner keeps busy (the run itself goes serially unless its config names another executor)."""
    typed = TrainingJob(*job)
    cfg = typed.config()
    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner, DEFENSES.load(cfg.defense).algo)
    try:
        cpus = learner.cpus_per_task()
    finally:
        learner.close()
    rid = run_id(cfg)
    return Shipping(replace(typed, root=SANDBOX_ROOT).args(), {f"runs/{rid}": run_path(typed.root, rid)}, cpus,
                    typed.root)


def attack_files(job: tuple) -> Shipping:
    """An attack on a run's victim needs that run folder (its victims and earlier attacks); the run is then
    named by id, since the worker's copy lives in its own results root. Victim files and zoo agents are read
    where the job runs (they must be readable on every node). Nothing is loaded here: the victim travels as
    its ``VictimRef``."""
    typed = AttackJob(*job)
    victim, root = typed.victim, typed.root
    if victim.kind == RUN:
        run = open_run(victim.ref, root)
        shipped = replace(typed, victim=replace(victim, ref=run.id), root=SANDBOX_ROOT)
        return Shipping(shipped.args(), {f"runs/{run.id}": run.path}, 1, root)
    args = replace(typed, root=SANDBOX_ROOT).args()
    if not family(victim.game).checkpointed_attacks:
        return Shipping(args, {}, 1, root)
    # a zoo victim's or a policy file's attack: its folder (a partial one resumes on the worker)
    folder = attack_folder(typed.attack, victim, typed.cfg, root).path
    return Shipping(args, {folder.relative_to(root).as_posix(): folder}, 1, root)


JOB_FILES: dict[Callable[..., Any], Callable[[tuple], Shipping]] = {train_job: train_files, attack_job: attack_files}
"""Per job function of this layer: how its jobs travel (``Shipping``). A job of a layer above declares its own
(``shipping_of``); a job with neither ships its arguments as they are and no files."""


def shipping_of(fn: Callable[..., Any], job: tuple) -> Shipping:
    """How ``job`` travels: ``JOB_FILES``' entry of ``fn``, else the ``shipping()`` its one argument declares,
    else its arguments and no files."""
    if fn in JOB_FILES:
        return JOB_FILES[fn](job)
    if len(job) == 1 and callable(getattr(job[0], "shipping", None)):
        return job[0].shipping()
    return Shipping(job, {})


@dataclass(frozen=True)
class JobReport:
    """What a job-level map produced: values of the jobs that finished, and one line per job that failed."""

    results: dict[int, Any]
    """Value of each job that finished, by its index in the job list."""
    errors: list[str]

    @property
    def values(self) -> list[Any]:
        return [self.results[i] for i in sorted(self.results)]


def describe(job: tuple) -> str:
    """A job in one short line: its leading plain arguments (game/defense/seed, or victim/attack)."""
    def word(arg: Any) -> str | None:
        if isinstance(arg, VictimRef):  # what names it, and its seat
            return f"{arg.tags.get('victim_ref')}/{arg.seat}"
        if isinstance(getattr(arg, "label", None), str):  # a job dataclass names itself
            return str(arg.label)
        return str(arg) if arg is not None and isinstance(arg, (str, int)) else None

    return "/".join(w for w in (word(a) for a in job[:4]) if w)


def _prepare(fn: Callable[..., Any], jobs: Sequence[tuple]) -> tuple[list[tuple | None], list[Shipping],
                                                                          dict[int, str]]:
    """Sandbox tasks for executors without the driver's files; a job whose inputs cannot be read fails alone."""
    tasks: list[tuple | None] = []
    shipping: list[Shipping] = []
    failed: dict[int, str] = {}
    for i, job in enumerate(jobs):
        try:
            ship = shipping_of(fn, job)
            tasks.append((fn, ship.args, pack(ship.mounts)))
        except Exception as err:  # noqa: BLE001 - one bad job must not stop the others
            failed[i], ship = one_line(err), Shipping(job, {})
            tasks.append(None)
        shipping.append(ship)
    return tasks, shipping, failed


def run_jobs(executor: Executor, fn: Callable[..., Any], jobs: Sequence[tuple],
             on_done: Callable[[Outcome, str], None] | None = None) -> JobReport:
    """``fn`` over ``jobs`` on ``executor``, as they finish; never stops at a failure (a user error, any other
    exception, a dead worker): each becomes ``"<job>: <one line>"``. ``on_done(outcome, job line)`` is called
    once per job (progress bars). Without a shared filesystem, the driver writes every job's files."""
    results: dict[int, Any] = {}
    errors: list[str] = []

    def record(out: Outcome) -> None:
        if out.ok:
            results[out.index] = out.value
        else:
            errors.append(f"{describe(jobs[out.index])}: {out.error}")
        if on_done:
            on_done(out, describe(jobs[out.index]))

    if executor.shares_filesystem:
        for out in executor.imap_unordered(fn, jobs):
            record(out)
        return JobReport(results, errors)

    tasks, shipping, failed = _prepare(fn, jobs)
    for i, message in failed.items():
        record(Outcome(i, error=message))
    live = [i for i, t in enumerate(tasks) if t is not None]
    for out in executor.imap_unordered(sandboxed, [tasks[i] for i in live], [shipping[i].cpus for i in live]):
        index = live[out.index]
        if out.ok:
            try:
                out = Outcome(index, apply(out.value, shipping[index].mounts, shipping[index].root))
            except (OSError, BenchError) as err:
                out = Outcome(index, error=f"writing its results: {one_line(err)}")
        else:
            out = Outcome(index, error=out.error)
        record(out)
    return JobReport(results, errors)
