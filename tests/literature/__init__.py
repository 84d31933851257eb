"""Tests of the literature victims; the original files come from ``../shared/reference/literature`` (byte copies
of the two repositories, never committed; ``BENCH_SHARED`` may point elsewhere) and tests that need them skip
when it is absent."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

SHARED = Path(os.environ.get("BENCH_SHARED", Path(__file__).resolve().parents[2] / ".." / "shared"))
LIT = SHARED / "reference" / "literature"
RETRAINED = LIT / "rl_adv_valuediff" / "MuJoCo" / "retrained-victim"
KAD_BOTH = RETRAINED / "our_attack" / "KickAndDefend" / "20200818_124108-0"
"""The one retrained victim shipped as both .npy and .pkl."""


def need_literature() -> Path:
    if not (LIT / "rl_robust_minimax").is_dir() or not RETRAINED.is_dir():
        pytest.skip(f"literature victims need ../shared (not found: {LIT}; set BENCH_SHARED)")
    return LIT
