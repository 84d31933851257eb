"""The kill-and-resume check every defense's tests share: a run stopped by an exception right after an
iteration leaves a checkpoint and no summary, and training again continues it from there."""
from __future__ import annotations

from typing import Callable

import pytest

from bench.core.config import RunConfig
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import run_id, train


class Interrupt(Exception):
    """Stands for a kill: raised from the per-iteration callback."""


def interrupt_and_resume(cfg: RunConfig, at: int, before_resume: Callable[[Run], None] | None = None) -> Run:
    """Train ``cfg`` until it is interrupted after iteration ``at``, check what the store holds, optionally damage
    it (``before_resume``, e.g. a torn row), resume, and return the finished run."""
    def stop(t: int, row: dict) -> None:
        if t == at:
            raise Interrupt

    with pytest.raises(Interrupt):
        train(cfg, default_root(), on_iteration=stop)
    run = Run(run_path(default_root(), run_id(cfg)))
    assert run.summary() is None and run.latest_checkpoint()[0] == at
    if before_resume is not None:
        before_resume(run)
    train(cfg, default_root())
    return run
