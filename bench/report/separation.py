"""Whether two defenses' attacker win rates are separated, counting both noises a rate carries.

A defense's attacker win rate varies for two reasons: which victims its training seeds produced (victim-seed
noise), and which episodes the evaluation happened to play (episode noise: a 50-episode rate of 5% has a
binomial standard error of 3 points). A range over two victims shows neither. So two defenses are ranked only
where a two-level (hierarchical) bootstrap separates them: each resample draws a defense's victim seeds with
replacement, then for each drawn victim its episodes with replacement (a binomial draw of its pooled wins over
its pooled episodes: the same distribution as resampling its 0/1 outcomes), and takes the difference of the
two defenses' mean rates. The 95% percentile interval of that difference must exclude 0.

With fewer than ``MIN_PAIRS`` victim seeds on either side, resampling victims cannot stand for victim-seed
noise (two victims give three distinct resamples), so no test is made and the pair is "not separated".
The transfer table (``bench.report.mujoco.transfer``) reuses ``separation`` on its own counts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench.report.paired import BOOTSTRAP_SEED, CONFIDENCE, MIN_PAIRS, RESAMPLES

HIERARCHICAL = "hierarchical bootstrap (victim seeds, then episodes within each)"


@dataclass(frozen=True)
class Separation:
    """The difference of mean rates a - b, its interval (NaN where no test was made) and the verdict."""

    diff: float
    lo: float
    hi: float
    separated: bool
    reason: str


def _draw(wins: np.ndarray, episodes: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """Mean rate per resample: victims drawn with replacement, then each drawn victim's episodes."""
    idx = rng.integers(0, len(wins), size=(resamples, len(wins)))
    n = episodes[idx]
    return (rng.binomial(n, wins[idx] / n) / n).mean(axis=1)


def separation(wins_a: np.ndarray, episodes_a: np.ndarray, wins_b: np.ndarray, episodes_b: np.ndarray,
               resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED, confidence: float = CONFIDENCE) -> Separation:
    """Whether defense a's attacker win rate differs from b's; one entry per victim seed on each side: the
    attacker wins and episodes pooled over that victim's attack runs (integers, episodes > 0)."""
    wa, na = np.asarray(wins_a, dtype=np.int64), np.asarray(episodes_a, dtype=np.int64)
    wb, nb = np.asarray(wins_b, dtype=np.int64), np.asarray(episodes_b, dtype=np.int64)
    if min(len(wa), len(wb)) == 0 or (na <= 0).any() or (nb <= 0).any():
        return Separation(math.nan, math.nan, math.nan, False, "no data")
    diff = float(np.mean(wa / na) - np.mean(wb / nb))
    if min(len(wa), len(wb)) < MIN_PAIRS:
        return Separation(diff, math.nan, math.nan, False, f"fewer than {MIN_PAIRS} victim seeds")
    rng = np.random.default_rng(seed)
    d = _draw(wa, na, resamples, rng) - _draw(wb, nb, resamples, rng)
    tail = (1.0 - confidence) / 2
    lo, hi = (float(v) for v in np.quantile(d, [tail, 1.0 - tail]))
    apart = lo > 0 or hi < 0
    return Separation(diff, lo, hi, apart, "interval excludes 0" if apart else "interval covers 0")


def pooled(frame, victim: str = "victim_id", rate: str = "attacker_win",
           episodes: str = "episodes") -> tuple[np.ndarray, np.ndarray]:
    """Per victim seed, the wins and episodes pooled over its attack runs (wins = rate x episodes, rounded)."""
    wins = (frame[rate].astype(float) * frame[episodes].astype(float)).round()
    grouped = frame.assign(_w=wins, _n=frame[episodes].astype(float)).groupby(victim, sort=True)[["_w", "_n"]].sum()
    return grouped["_w"].to_numpy(dtype=np.int64), grouped["_n"].to_numpy(dtype=np.int64)
