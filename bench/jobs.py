"""The units of work behind the CLI: one training run, one attack, and ``run_jobs``, which maps them over an
executor. Jobs are plain module-level functions of plain arguments, so any executor can ship them; on an
executor whose workers do not share the driver's files (Ray) each job also names the files it needs
(``JOB_FILES``) and runs in a sandbox, and the driver writes the run store (``bench.sandbox``)."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import games
from attacks import ATTACKS
from attacks.base import AttackConfig
from bench.core.config import RunConfig, from_dict, resolve
from bench.core.errors import BenchError
from bench.core.executor import Executor, Outcome, one_line
from bench.core.learners import make_learner
from bench.core.policy import Policy, load_policy, load_policy_with_meta
from bench.core.store import Run, open_run, results_root, run_path, write_csv, write_json
from defenses import DEFENSES


def run_id(cfg: RunConfig) -> str:
    """Readable and unique: game, defense, K (as the defense uses it), seed, and the hash of the config."""
    k = DEFENSES.load(cfg.defense)(cfg).pool_size()
    return f"{cfg.game}__{cfg.defense}__K{k}__s{cfg.seed}__{cfg.digest()}"


def build_config(game: str, defense: str, seed: int, preset: str, overrides: dict[str, Any]) -> RunConfig:
    """Resolve and validate names first, so a typo fails before any work starts."""
    try:
        games.spec(game)
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None
    algo = DEFENSES.load(defense).algo
    if seed < 0:
        raise BenchError(f"seed must be >= 0, got {seed}")
    cfg = resolve(game, defense, seed, preset, overrides)
    make_learner(cfg.game, cfg.game_kwargs, cfg.learner, algo).close()  # bad parameters fail here, before any files
    if cfg.executor == "ray":  # so does a missing Ray or an unreachable cluster
        check_ray()
    return cfg


def check_ray() -> None:
    """Ray importable and, where ``RAY_ADDRESS`` names a cluster, listening (seconds, not Ray's minutes)."""
    from bench.core.executor import check_reachable, import_ray

    import_ray()
    if os.environ.get("RAY_ADDRESS"):
        check_reachable(os.environ["RAY_ADDRESS"])


def train(cfg: RunConfig, resume: bool = True, on_iteration: Callable[[int, dict], None] | None = None) -> tuple[str, dict]:
    """Train (or resume, or return the finished summary of) the run that ``cfg`` names."""
    run = Run(run_path(run_id(cfg)))
    if run.exists():
        if from_dict(run.config()) != cfg:
            raise BenchError(f"run {run.id} exists with a different config")
        if run.summary() is not None and resume:
            return run.id, run.summary()
        if not resume:
            raise BenchError(f"run {run.id} already exists; pass --resume to continue it")
    else:
        run.create(cfg.to_dict(), cfg.seed)
    defense = DEFENSES.load(cfg.defense)(cfg)
    return run.id, defense.train(run, resume=True, on_iteration=on_iteration)


def train_job(game: str, defense: str, seed: int, preset: str, overrides: dict[str, Any]) -> tuple[str, dict]:
    """Picklable wrapper for executors."""
    return train(build_config(game, defense, seed, preset, overrides))


def resolve_victim(run_ref: str | None, victim: str | None, player: int) -> tuple[Policy, str, dict, Path]:
    """The victim policy, its game id and kwargs, and the folder its attack results go to."""
    if player not in (0, 1):
        raise BenchError(f"player must be 0 or 1, got {player}")
    if run_ref:
        run = open_run(run_ref)
        cfg = run.config()
        stem = run.victims / f"player_{player}"
        return load_policy(stem), cfg["game"], cfg.get("game_kwargs", {}), run.path / "attacks"
    if victim and victim.startswith("zoo:"):
        from bench.zoo.resolve import resolve_victim as resolve_zoo

        policy, game, _ = resolve_zoo(victim, player)
        tag = victim.replace(":", "_")
        # the games' default physics is MuJoCo 1.31's, the zoo agents' own: no game kwargs needed
        return policy, game, {}, results_root() / "attacks" / tag
    if victim:
        policy, meta = load_policy_with_meta(Path(victim))
        if "game" not in meta:
            raise BenchError(f"policy {victim} does not say which game it plays")
        return policy, meta["game"], meta.get("game_kwargs", {}), results_root() / "attacks" / Path(victim).stem
    raise BenchError("give --run RUN or --victim (a policy file or zoo:<game>:v<N>)")


def attack_job(run_ref: str | None, victim: str | None, player: int, attack: str, cfg: AttackConfig) -> dict:
    """Train/compute one attack and store its curve and summary; an existing result is returned as is."""
    policy, game, kwargs, root = resolve_victim(run_ref, victim, player)
    cls = ATTACKS.load(attack)
    family = games.spec(game).family
    if family not in cls.families:
        raise BenchError(f"attack {attack!r} runs on {', '.join(cls.families)} games, not on {game} ({family})")
    out = root / f"{attack}_p{player}_s{cfg.seed}"
    if (out / "summary.json").is_file():
        from bench.core.store import read_json

        return read_json(out / "summary.json")
    out.mkdir(parents=True, exist_ok=True)
    cfg = AttackConfig(**{**cfg.__dict__, "game_kwargs": {**kwargs, **cfg.game_kwargs}})
    result = cls().run(game, policy, player, cfg, out)
    write_csv(out / "curve.csv", result.curve.to_dict("records"))
    summary = {**result.summary, "game": game, "victim": run_ref or victim}
    write_json(out / "summary.json", summary)
    return summary


# -- mapping jobs over an executor ---------------------------------------------------------------------------
Mounts = dict[str, Path]


def train_files(job: tuple) -> tuple[tuple, Mounts, int]:
    """A training job needs its run folder (a partial run resumes, a finished one is read back) and asks the
    CPUs its learner keeps busy (the run itself goes serially unless its config names another executor)."""
    cfg = build_config(*job)
    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner, DEFENSES.load(cfg.defense).algo)
    try:
        cpus = learner.cpus_per_task()
    finally:
        learner.close()
    rid = run_id(cfg)
    return job, {f"runs/{rid}": run_path(rid)}, cpus


def attack_files(job: tuple) -> tuple[tuple, Mounts, int]:
    """An attack on a run's victim needs that run folder (its victims and earlier attacks); the run is then
    named by id, since the worker's copy lives in its own results root. Victim files and zoo agents are read
    where the job runs (they must be readable on every node)."""
    run_ref, victim, player, attack, cfg = job
    if not run_ref:
        return job, {}, 1
    run = open_run(run_ref)
    return (run.id, victim, player, attack, cfg), {f"runs/{run.id}": run.path}, 1


JOB_FILES: dict[Callable[..., Any], Callable[[tuple], tuple[tuple, Mounts, int]]] = {
    train_job: train_files, attack_job: attack_files}
"""Per job function: its arguments as the worker sees them, the driver files it reads or writes, its CPUs."""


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
    """A job in one short line: its leading plain arguments (game/defense/seed, or run/victim/player)."""
    return "/".join(str(a) for a in job[:4] if a is not None and isinstance(a, (str, int)))


def _prepare(fn: Callable[..., Any], jobs: Sequence[tuple]) -> tuple[list[tuple | None], list[Mounts], list[int],
                                                                          dict[int, str]]:
    """Sandbox tasks for executors without the driver's files; a job whose inputs cannot be read fails alone."""
    from bench.sandbox import pack

    files_of = JOB_FILES.get(fn, lambda job: (job, {}, 1))
    tasks: list[tuple | None] = []
    mounts: list[Mounts] = []
    cpus: list[int] = []
    failed: dict[int, str] = {}
    for i, job in enumerate(jobs):
        try:
            args, mount, ask = files_of(job)
            tasks.append((fn, args, pack(mount)))
        except Exception as err:  # noqa: BLE001 - one bad job must not stop the others
            failed[i], mount, ask = one_line(err), {}, 1
            tasks.append(None)
        mounts.append(mount)
        cpus.append(ask)
    return tasks, mounts, cpus, failed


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
    from bench.sandbox import apply, sandboxed

    tasks, mounts, cpus, failed = _prepare(fn, jobs)
    for i, message in failed.items():
        record(Outcome(i, error=message))
    live = [i for i, t in enumerate(tasks) if t is not None]
    for out in executor.imap_unordered(sandboxed, [tasks[i] for i in live], [cpus[i] for i in live]):
        index = live[out.index]
        if out.ok:
            try:
                out = Outcome(index, apply(out.value, mounts[index]))
            except OSError as err:
                out = Outcome(index, error=f"writing its results: {one_line(err)}")
        else:
            out = Outcome(index, error=out.error)
        record(out)
    return JobReport(results, errors)
