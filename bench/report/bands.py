"""Bands of the report's curves: mean and min-max over units (runs, attack seeds), aligned on an x column.

Shared by both families: the Euclidean convergence and attack curves (``bench.report.euclidean.curves``) and the
MuJoCo Figure 1 (``bench.report.mujoco.aggregate``) all draw their bands from ``band``.
"""
from __future__ import annotations

from typing import Sequence

import pandas as pd

BAND_COLUMNS = ("mean", "min", "max", "units")


def band(frame: pd.DataFrame, keys: Sequence[str], x: str, y: str, unit: str) -> pd.DataFrame:
    """Mean and min-max of ``y`` over units (runs, attack seeds) per group, aligned on ``x``; a unit that
    stopped early is carried forward with its last value, so a converged run keeps counting."""
    parts = []
    data = frame.dropna(subset=[y])
    for group, sub in data.groupby(list(keys), sort=False):
        wide = sub.pivot_table(index=x, columns=unit, values=y, aggfunc="last").sort_index().ffill()
        stats = pd.DataFrame({x: wide.index.to_numpy(), "mean": wide.mean(axis=1).to_numpy(),
                              "min": wide.min(axis=1).to_numpy(), "max": wide.max(axis=1).to_numpy(),
                              "units": wide.notna().sum(axis=1).to_numpy()})
        for key, value in zip(keys, group):
            stats.insert(list(keys).index(key), key, value)
        parts.append(stats)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=[*keys, x, *BAND_COLUMNS])
