"""The machine a timing came from: CPU model, CPU count, load average.

Why: wall seconds mean nothing without the machine and how busy it was (the same Euclidean reproduction took
more than twice as long on one 2-core machine as on another: ``results/reference/README.md``), so ``bench
reproduce`` prints and records these beside its wall
time. Linux reads the model from ``/proc/cpuinfo``; elsewhere ``platform.processor()`` or ``unknown``.
"""
from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

CPUINFO = Path("/proc/cpuinfo")


def cpu_model(cpuinfo: Path = CPUINFO) -> str:
    """The first ``model name`` of ``cpuinfo`` (Linux), else the platform's processor string, else unknown."""
    try:
        for line in cpuinfo.read_text(errors="replace").splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and value.strip():
                return " ".join(value.split())
    except OSError:
        pass
    return platform.processor() or "unknown"


def load_average() -> list[float] | None:
    """The 1, 5 and 15-minute load averages, or None where the OS has none."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (OSError, AttributeError):
        return None


def machine_record(load_at_start: list[float] | None) -> dict[str, Any]:
    """What a reproduction records about its machine: model, CPUs, load average at its start and at its end."""
    return {"cpu_model": cpu_model(), "cpus": os.cpu_count(), "loadavg_start": load_at_start,
            "loadavg_end": load_average()}


def describe(record: dict[str, Any]) -> str:
    """One line for the console: ``on <model> (<n> CPUs), load average <start> at start, <end> at end``."""
    def five(load: list[float] | None) -> str:
        return f"{load[1]:.2f}" if load else "n/a"

    return (f"on {record['cpu_model']} ({record['cpus']} CPUs), 5-minute load average "
            f"{five(record['loadavg_start'])} at start, {five(record['loadavg_end'])} at end")


def machine_line() -> str:
    """The machine now, for a benchmark's header: ``<model>, <n> CPUs, load average <1>, <5>, <15>``."""
    load = load_average()
    shown = ", ".join(f"{v:.2f}" for v in load) if load else "n/a"
    return f"{cpu_model()}, {os.cpu_count()} CPUs, load average {shown}"


def revision_line() -> str:
    """The code's commit for a written table (``bench.core.store.source_revision``, short), with
    `` (uncommitted changes)`` where tracked files differ from it; ``unknown`` outside a git checkout."""
    from bench.core.store import source_revision

    rev = source_revision()
    if rev["git_commit"] == "unknown":
        return "unknown"
    return rev["git_commit"][:7] + (" (uncommitted changes)" if rev["git_dirty"] else "")
