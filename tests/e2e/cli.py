"""Running the ``bench`` command as a user does, in a subprocess with its own results folder, for the e2e tests."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def bench(*args: str, cwd: Path, check: bool = True) -> subprocess.CompletedProcess:
    """``python -m bench.cli ARGS`` in ``cwd`` with ``BENCH_RESULTS=cwd/results``; asserts exit 0 if ``check``."""
    env = {**os.environ, "BENCH_RESULTS": str(cwd / "results"), "COLUMNS": "200"}
    out = subprocess.run([sys.executable, "-m", "bench.cli", *args], cwd=cwd, env=env, capture_output=True,
                         text=True, timeout=600)
    if check:
        assert out.returncode == 0, out.stdout + out.stderr
    return out
