"""Whether two defenses' attacker win rates differ, tested at the level of victim seeds only.

A defense's attacker win rate varies for two reasons: which victims its training seeds produced (victim-seed
noise), and which episodes the evaluation happened to play (episode noise). Each seed's observed rate already
carries its episode noise, so the honest unit is the per-seed rate, and the test is over seeds alone:

- Welch's t on the two defenses' per-seed rates (unequal variances, unpaired), or
- a paired t on the per-seed differences where the two defenses share their seeds' training start
  (``PAIRED``: PATROL and MM-FATROL with the same seed train identically until the schedule diverges, so their
  victims are not independent samples).

A two-level bootstrap that also redraws each seed's episodes counts the episode noise twice and its percentile
interval over 5 seeds is too narrow: ``tests/report/test_separation_fpr.py`` keeps it as the replaced
reference and shows it missing the nominal false-positive rate where these t tests hold it.

The pairs a table tests in one group (game, seat, attack or adversary, objective) form a family, corrected by
Holm's step-down method; each comparison carries n per side, the test, the Holm-corrected p, the (uncorrected)
95% t interval of the difference and the minimum difference it could detect with 80% power at two-sided
alpha 0.05 (uncorrected), from the measured between-seed SD and the episode count. Three states, never
"not separated" without a test: ``not tested (n < MIN_SEEDS)``, ``not separated``, ``separated``; and
``identical victims: not tested`` where the paired runs exported byte-identical victims.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy import stats

METHOD = ("t-test over victim seeds (Welch's t on per-seed attacker win rates; paired t on per-seed differences "
          "where two defenses share their seeds' training start), Holm-corrected within each group")
MIN_SEEDS = 3
"""Fewest victim seeds a side for a test: a t-test needs a variance on each side, and 3 gives 2 degrees of
freedom a side; below it the comparison is "not tested"."""
ALPHA = 0.05
POWER = 0.8
PAIRED = frozenset({"patrol", "mmfatrol"})
"""Defenses whose runs with the same seed share their training start (compared by a paired t)."""
WELCH, PAIRED_T = "Welch's t", "paired t"
SEPARATED, NOT_SEPARATED = "separated", "not separated"
NOT_TESTED = f"not tested (n < {MIN_SEEDS})"
IDENTICAL = "identical victims: not tested"
UNCOMMITTED = "victims not committed"


@dataclass(frozen=True)
class Comparison:
    """Defense a against b within one group: a's mean rate minus b's, its interval and p (NaN where no test
    ran), the Holm-corrected p, the minimum detectable difference, and the state."""

    a: str
    b: str
    n_a: int
    n_b: int
    test: str
    diff: float
    lo: float
    hi: float
    p: float
    mdd: float
    state: str
    p_holm: float = math.nan
    note: str = ""
    """``UNCOMMITTED`` where the victims' weights were absent, so their identity could not be checked."""

    @property
    def tested(self) -> bool:
        return not math.isnan(self.p)


def welch(a: np.ndarray, b: np.ndarray, confidence: float = 1 - ALPHA) -> tuple[np.ndarray, ...]:
    """Welch's t along the last axis (vectorised over leading axes): mean difference a - b, two-sided p, the
    t interval's bounds and the Welch-Satterthwaite degrees of freedom. Zero variance on both sides gives
    p = 1 for equal means and 0 otherwise (the difference is then exact)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    va, vb = a.var(axis=-1, ddof=1) / a.shape[-1], b.var(axis=-1, ddof=1) / b.shape[-1]
    se = np.sqrt(va + vb)
    with np.errstate(divide="ignore", invalid="ignore"):
        df = (va + vb) ** 2 / (va ** 2 / (a.shape[-1] - 1) + vb ** 2 / (b.shape[-1] - 1))
    return _t(a.mean(axis=-1) - b.mean(axis=-1), se, np.where(np.isfinite(df), df, 1.0), confidence)


def paired(d: np.ndarray, confidence: float = 1 - ALPHA) -> tuple[np.ndarray, ...]:
    """The paired t on differences ``d`` along the last axis: mean, two-sided p, interval bounds, df."""
    d = np.asarray(d, dtype=float)
    n = d.shape[-1]
    return _t(d.mean(axis=-1), np.sqrt(d.var(axis=-1, ddof=1) / n), np.full(d.shape[:-1], n - 1.0), confidence)


def _t(diff: np.ndarray, se: np.ndarray, df: np.ndarray, confidence: float) -> tuple[np.ndarray, ...]:
    with np.errstate(divide="ignore", invalid="ignore"):
        t = diff / se
        p = np.where(se > 0, 2 * stats.t.sf(np.abs(t), df), np.where(diff == 0, 1.0, 0.0))
    half = stats.t.ppf(0.5 + confidence / 2, df) * se
    return diff, p, diff - half, diff + half, df


def detectable(var_a: float, n_a: int, var_b: float, n_b: int, df: float) -> float:
    """The difference a two-sided t-test at ALPHA detects with probability POWER, from each side's per-seed
    variance (``unit_variance``) and seeds: (t_{1-alpha/2} + t_{power}) x the standard error."""
    se = math.sqrt(var_a / n_a + var_b / n_b) if n_b else math.sqrt(var_a / n_a)
    return float((stats.t.ppf(1 - ALPHA / 2, df) + stats.t.ppf(POWER, df)) * se)


def unit_variance(rates: np.ndarray, episodes: np.ndarray) -> float:
    """Variance of one seed's rate: the between-seed variance (the measured one less the episodes' binomial
    share, floored at 0) plus the binomial variance at the episodes played, so a sample that happens to vary
    less than its episodes allow still counts their noise."""
    p = float(np.mean(rates))
    binomial = p * (1 - p) / float(np.mean(episodes))
    between = max(0.0, float(np.var(rates, ddof=1)) - binomial)
    return between + binomial


@dataclass(frozen=True)
class Side:
    """One defense's victims in a group: per victim seed, its rate, episodes and victims' digest ("" where
    the weights are absent)."""

    name: str
    rates: pd.Series
    episodes: pd.Series
    digests: pd.Series


def side(name: str, units: pd.DataFrame) -> Side:
    """Per victim seed, the wins and episodes pooled over its units (attack runs, or one transfer file)."""
    wins = (units["attacker_win"].astype(float) * units["episodes"].astype(float)).round()
    g = units.assign(_w=wins, _n=units["episodes"].astype(float)).groupby("victim_seed", sort=True)
    n = g["_n"].sum()
    digest = g["victim_digest"].first() if "victim_digest" in units else pd.Series("", index=n.index)
    return Side(name, g["_w"].sum() / n, n, digest.fillna("").astype(str))


def compare(a: Side, b: Side) -> Comparison:
    """One comparison (uncorrected): paired by seed where both defenses are in PAIRED, else Welch's t."""
    na, nb = len(a.rates), len(b.rates)
    diff = float(a.rates.mean() - b.rates.mean()) if na and nb else math.nan
    is_paired = a.name in PAIRED and b.name in PAIRED
    shared = a.rates.index.intersection(b.rates.index)
    da, db = a.digests.reindex(shared).fillna(""), b.digests.reindex(shared).fillna("")
    note = UNCOMMITTED if is_paired and ((da == "").any() or (db == "").any()) else ""
    base = Comparison(a.name, b.name, na, nb, PAIRED_T if is_paired else WELCH, diff, math.nan, math.nan,
                      math.nan, math.nan, NOT_TESTED, note=note)
    if is_paired and len(shared) and not note and (da == db).all():
        return replace(base, state=IDENTICAL)
    if is_paired:
        if len(shared) < MIN_SEEDS:
            return replace(base, n_a=len(shared), n_b=len(shared))
        d = (a.rates[shared] - b.rates[shared]).to_numpy()
        mean, p, lo, hi, df = (float(v) for v in paired(d))
        var = unit_variance(d, np.minimum(a.episodes[shared], b.episodes[shared]).to_numpy())
        return replace(base, n_a=len(shared), n_b=len(shared), diff=mean, lo=lo, hi=hi, p=p,
                       mdd=detectable(max(var, _binomial_pair(a, b, shared)), len(shared), 0.0, 0, df),
                       state=NOT_SEPARATED)
    if min(na, nb) < MIN_SEEDS:
        return base
    _, p, lo, hi, df = (float(v) for v in welch(a.rates.to_numpy(), b.rates.to_numpy()))
    mdd = detectable(unit_variance(a.rates.to_numpy(), a.episodes.to_numpy()), na,
                     unit_variance(b.rates.to_numpy(), b.episodes.to_numpy()), nb, df)
    return replace(base, lo=lo, hi=hi, p=p, mdd=mdd, state=NOT_SEPARATED)


def _binomial_pair(a: Side, b: Side, seeds: pd.Index) -> float:
    """The episodes' binomial variance of one seed's difference (the floor of a paired unit's variance)."""
    pa, pb = float(a.rates[seeds].mean()), float(b.rates[seeds].mean())
    return pa * (1 - pa) / float(a.episodes[seeds].mean()) + pb * (1 - pb) / float(b.episodes[seeds].mean())


def holm(p: list[float]) -> list[float]:
    """Holm's step-down adjusted p-values (monotone, capped at 1), in the input order."""
    order = np.argsort(p, kind="stable")
    m, out, running = len(p), [math.nan] * len(p), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


def family(comparisons: list[Comparison]) -> list[Comparison]:
    """Holm over the comparisons that ran a test; each tested one is ``separated`` where its corrected p is
    below ALPHA. Untested ones keep their state."""
    tested = [c for c in comparisons if c.tested]
    adjusted = dict(zip((id(c) for c in tested), holm([c.p for c in tested])))
    return [replace(c, p_holm=adjusted[id(c)], state=SEPARATED if adjusted[id(c)] < ALPHA else NOT_SEPARATED)
            if c.tested else c for c in comparisons]


def family_name(tested: int, group: str) -> str:
    """``Holm over the 3 defense pairs of <group>``: the family a corrected p belongs to."""
    return f"Holm over the {tested} tested defense pair{'s' if tested != 1 else ''} of {group}"
