"""The tests of pre-registered hypotheses about attacker win rates: a defense's victim seeds against one fixed
reference victim (superiority, non-inferiority), and two defenses paired by seed (equivalence, TOST).

Pure functions of per-seed rates. The reference (the zoo victim) is one fixed policy, so its rate carries only
episode noise: its binomial variance p(1 - p) / m enters the difference's standard error beside the seeds'
between-seed variance, with Welch-Satterthwaite degrees of freedom (the reference's side counts m - 1). Each
verdict is read from a one-sided bound at the corrected level (``alpha``): supported, rejected (the data show
the opposite of the claim), or inconclusive (the interval allows both).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

SUPPORTED, REJECTED, INCONCLUSIVE = "supported", "rejected", "inconclusive"


@dataclass(frozen=True)
class Verdict:
    """One hypothesis's estimate (a difference of rates), its interval (each bound one-sided at ``alpha``, so
    together the 1 - 2 alpha two-sided interval) and the verdict."""

    estimate: float
    lo: float
    hi: float
    n: int
    alpha: float
    verdict: str


def _bounds(estimate: float, se: float, df: float, n: int, alpha: float) -> tuple[float, float]:
    if n < 2 or math.isnan(se):
        return math.nan, math.nan
    half = float(stats.t.ppf(1 - alpha, df)) * se
    return estimate - half, estimate + half


def versus_reference(rates: np.ndarray, ref_wins: int, ref_episodes: int) -> tuple[float, float, float]:
    """Mean per-seed rate minus the reference's rate, its standard error (seeds' variance / n plus the
    reference's binomial variance) and Welch-Satterthwaite degrees of freedom."""
    rates = np.asarray(rates, dtype=float)
    n, p = rates.size, ref_wins / ref_episodes
    if n < 2:
        return float(rates.mean() - p) if n else math.nan, math.nan, math.nan
    vs, vr = rates.var(ddof=1) / n, p * (1 - p) / ref_episodes
    se = math.sqrt(vs + vr)
    parts = vs ** 2 / (n - 1) + (vr ** 2 / (ref_episodes - 1) if vr else 0.0)
    df = (vs + vr) ** 2 / parts if parts else float(n - 1)
    return float(rates.mean() - p), se, df


def superiority(rates: np.ndarray, ref_wins: int, ref_episodes: int, alpha: float) -> Verdict:
    """H: the seeds' rate exceeds the reference's. Supported where the lower bound is above 0, rejected where
    the upper bound is below 0."""
    est, se, df = versus_reference(rates, ref_wins, ref_episodes)
    lo, hi = _bounds(est, se, df, len(rates), alpha)
    verdict = SUPPORTED if lo > 0 else REJECTED if hi < 0 else INCONCLUSIVE
    return Verdict(est, lo, hi, len(rates), alpha, verdict)


def non_inferiority(rates: np.ndarray, ref_wins: int, ref_episodes: int, margin: float, alpha: float) -> Verdict:
    """H: the seeds' rate exceeds the reference's by less than ``margin``. Supported where the upper bound is
    below the margin, rejected where the lower bound is above it."""
    est, se, df = versus_reference(rates, ref_wins, ref_episodes)
    lo, hi = _bounds(est, se, df, len(rates), alpha)
    verdict = SUPPORTED if hi < margin else REJECTED if lo > margin else INCONCLUSIVE
    return Verdict(est, lo, hi, len(rates), alpha, verdict)


def equivalence(differences: np.ndarray, margin: float, alpha: float) -> Verdict:
    """H: two defenses paired by seed differ by less than ``margin`` (TOST: both one-sided tests at ``alpha``,
    i.e. the 1 - 2 alpha interval inside (-margin, margin)). Rejected where the interval lies wholly beyond
    a margin. Every difference equal gives a zero-width interval (the difference is then exact)."""
    d = np.asarray(differences, dtype=float)
    n = d.size
    se = float(d.std(ddof=1) / math.sqrt(n)) if n >= 2 else math.nan
    lo, hi = _bounds(float(d.mean()) if n else math.nan, se, n - 1.0, n, alpha)
    verdict = (SUPPORTED if -margin < lo and hi < margin else
               REJECTED if lo > margin or hi < -margin else INCONCLUSIVE)
    return Verdict(float(d.mean()) if n else math.nan, lo, hi, n, alpha, verdict)
