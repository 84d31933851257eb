"""Shutting down the persistent worker processes of the asynchronous (A3C) learners, in one place."""
from __future__ import annotations

from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess


def stop_workers(pool: list[tuple[BaseProcess, Connection]], timeout: float = 5.0) -> None:
    """Ask each worker to exit (a ``None`` job), wait ``timeout`` seconds, and terminate one that is still
    inside a job (e.g. one whose train call failed), so no worker outlives its learner."""
    for proc, conn in pool:
        try:
            conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        proc.join(timeout=timeout)
        if proc.is_alive():
            proc.terminate()
            proc.join()
