"""Training jobs: the run id and validated config of a training run, and the run itself (trained, resumed, or read
back when finished) under a results root given as a value. A ``TrainingJob`` names one; ``train_job`` is the
plain-argument form executors ship (``bench.jobs.mapping``), in the order ``TrainingJob.args`` gives."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import games
from bench.core.config import RunConfig, from_dict, resolve
from bench.core.errors import BenchError
from bench.core.exec import EXECUTORS
from bench.core.game_learner import make_learner
from bench.core.store import Run, run_path
from defenses import DEFENSES


@dataclass(frozen=True)
class TrainingJob:
    """One training run as a unit of work: the run's settings, then the results root it is stored under."""

    game: str
    defense: str
    seed: int
    preset: str
    overrides: dict[str, Any]
    """``--set`` style overrides of the preset (``{}``: the preset's own run)."""
    root: Path

    def args(self) -> tuple[str, str, int, str, dict[str, Any], Path]:
        """The plain arguments of ``train_job``, as executors ship them."""
        return self.game, self.defense, self.seed, self.preset, self.overrides, self.root

    def config(self) -> RunConfig:
        """The run's validated config (``build_config``: a bad name or parameter fails here)."""
        return build_config(self.game, self.defense, self.seed, self.preset, self.overrides)

    def done(self) -> bool:
        """Whether the run is finished and stored (its folder holds ``summary.json``)."""
        return run_path(self.root, run_id(self.config())).joinpath("summary.json").is_file()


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
    EXECUTORS.load(cfg.executor).preflight()  # so does a missing Ray or an unreachable cluster
    return cfg


def train(cfg: RunConfig, root: Path, resume: bool = True,
          on_iteration: Callable[[int, dict], None] | None = None) -> tuple[str, dict]:
    """Train (or resume, or return the finished summary of) the run that ``cfg`` names, under ``root/runs``."""
    run = Run(run_path(root, run_id(cfg)))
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


def train_job(game: str, defense: str, seed: int, preset: str, overrides: dict[str, Any], root: Path
              ) -> tuple[str, dict]:
    """Picklable wrapper for executors: the run's settings, then the results root it is stored under."""
    return train(build_config(game, defense, seed, preset, overrides), root)
