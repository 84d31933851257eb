"""Executors run independent tasks (pool updates, payoff cells, whole runs) serially or in local processes,
through one ``map`` (a Ray executor plugs in here with the deep-RL learners). Tasks carry their own seeds, so every executor gives identical results."""
from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable, Sequence

from bench.core.errors import BenchError


class Executor:
    """Serial execution; the base of the others."""

    name = "serial"

    def map(self, fn: Callable[..., Any], tasks: Sequence[tuple]) -> list[Any]:
        """``[fn(*t) for t in tasks]``, in order."""
        return [fn(*t) for t in tasks]

    def close(self) -> None:
        return None


def _star(args: tuple[Callable[..., Any], tuple]) -> Any:
    fn, task = args
    return fn(*task)


class ProcessExecutor(Executor):
    """A pool of forked local processes, started once and reused."""

    name = "process"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None

    def map(self, fn: Callable[..., Any], tasks: Sequence[tuple]) -> list[Any]:
        if len(tasks) <= 1:
            return super().map(fn, tasks)
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"))
        return list(self._pool.map(_star, [(fn, t) for t in tasks]))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def make_executor(name: str, workers: int = 2) -> Executor:
    """Executor by name: serial, process or ray."""
    if name == "serial":
        return Executor()
    if name == "process":
        return ProcessExecutor(workers)
    raise BenchError(f"unknown executor {name!r}; valid: process, serial (Ray arrives with the deep-RL learners)")
