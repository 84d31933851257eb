"""Paired comparisons of two arms' costs to convergence, with censored runs counted, never dropped.

Two arms (say MM-FATROL and PATROL) run with the same seeds, so their runs pair by seed: the same initial
pools, the same evaluation streams. A run that never converged is *censored*: its cost is at least what it
spent (its budget, or where the stop rule ended it). Censored costs are counted at that value, and the
reduction ``1 - mean(a) / mean(b)`` over pairs says which way the censoring can move it:

- no censored run: ``exact``;
- only arm ``a`` censored (its true costs are larger): the true reduction is at most the figure, ``at most``;
- only arm ``b`` censored: the true reduction is at least the figure, ``at least``;
- both: ``unbounded`` (the figure is only what was measured).

The interval is scipy's paired percentile bootstrap (``scipy.stats.bootstrap(..., paired=True)``), seeded;
with fewer than 2 pairs there is no interval (and no figure point).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

MIN_PAIRS = 2
CONFIDENCE = 0.95
RESAMPLES = 2000
BOOTSTRAP_SEED = 0
EXACT, AT_MOST, AT_LEAST, UNBOUNDED = "exact", "at most", "at least", "unbounded"


@dataclass(frozen=True)
class Paired:
    """One paired reduction: the figure, its interval, how many pairs, and what censoring allows."""

    reduction: float
    lo: float
    hi: float
    pairs: int
    censored_a: int
    censored_b: int

    @property
    def status(self) -> str:
        if self.censored_a and self.censored_b:
            return UNBOUNDED
        if self.censored_a:
            return AT_MOST
        return AT_LEAST if self.censored_b else EXACT

    def fields(self, prefix: str) -> dict[str, float | int | str]:
        """Flat columns for a result table (``prefix`` names the comparison and cost)."""
        return {prefix: self.reduction, f"{prefix}_lo": self.lo, f"{prefix}_hi": self.hi,
                f"{prefix}_pairs": self.pairs, f"{prefix}_censored_a": self.censored_a,
                f"{prefix}_censored_b": self.censored_b, f"{prefix}_status": self.status}


def ratio_reduction(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """``1 - mean(a) / mean(b)`` along ``axis`` (vectorised for the bootstrap)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return 1.0 - np.mean(a, axis=axis) / np.mean(b, axis=axis)


def paired_reduction(a: np.ndarray, b: np.ndarray, censored_a: np.ndarray, censored_b: np.ndarray,
                     resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED,
                     confidence: float = CONFIDENCE) -> Paired:
    """The reduction of arm ``a`` against arm ``b`` over pairs (equal-length arrays, one entry per seed)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = int(a.size)
    ca, cb = int(np.sum(censored_a)), int(np.sum(censored_b))
    if n == 0 or np.mean(b) == 0:
        return Paired(math.nan, math.nan, math.nan, n, ca, cb)
    point = float(ratio_reduction(a, b))
    if n < MIN_PAIRS:
        return Paired(point, math.nan, math.nan, n, ca, cb)
    if np.all(a == a[0]) and np.all(b == b[0]):  # every resample is the same: the interval is the point
        return Paired(point, point, point, n, ca, cb)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns on degenerate resamples of tiny samples; the CI stands
        res = stats.bootstrap((a, b), ratio_reduction, paired=True, vectorized=True, n_resamples=resamples,
                              confidence_level=confidence, method="percentile",
                              random_state=np.random.default_rng(seed))
    return Paired(point, float(res.confidence_interval.low), float(res.confidence_interval.high), n, ca, cb)
