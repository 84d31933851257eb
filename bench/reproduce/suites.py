"""``bench reproduce --suite NAME``: the suite by name (``SUITES``), each in its own module."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.core.errors import BenchError
from bench.reproduce.plan import SUITES, Plan, run_phase


def reproduce(suite: str, plan: Plan, root: Path, progress: Any = None) -> dict[str, Any]:
    """Train, attack and report ``suite`` under the results root ``root``; returns the counts, errors, wall
    seconds of each phase and the machine."""
    if suite not in SUITES:
        raise BenchError(f"unknown suite {suite!r}; valid: {', '.join(SUITES)}")
    if suite == "mujoco":
        from bench.reproduce.mujoco import reproduce_mujoco

        return reproduce_mujoco(plan, root, progress, run_phase)
    from bench.reproduce.euclidean import reproduce_euclidean

    return reproduce_euclidean(plan, root, progress)
