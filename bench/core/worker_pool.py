"""Shutting down the persistent worker processes of the asynchronous (A3C) learners, in one place."""
from __future__ import annotations

import signal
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


def reset_inherited_signals() -> None:
    """Called first in a forked worker: drop the SIGTERM/SIGINT handlers inherited from the parent. Under Ray
    the parent is a Ray worker whose SIGTERM handler disconnects it from its raylet; run by a child being
    terminated (``stop_workers``), that handler would take the parent's connection down with it."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group; the parent stops its workers
