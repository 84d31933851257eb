"""Aggregates as the field reports them (Agarwal et al. 2021, the ``rliable`` library): the interquartile mean
(IQM) of scores over runs x tasks with stratified bootstrap intervals, and the probability of improvement.

Implemented here with numpy and scipy rather than imported: ``rliable`` (1.2.0) needs ``arch`` < 8, which does
not import under pandas 3, and ``arch`` 8+ rejects the random state ``rliable`` passes it. The estimators are
``rliable``'s: IQM is ``scipy.stats.trim_mean(scores, 0.25)`` over every run x task; a stratified bootstrap
redraws the runs of each task independently, with replacement; the probability that X improves on Y is, per
task, the Mann-Whitney ``P(X > Y) + P(X = Y) / 2`` over the two sets of runs, averaged over tasks. Intervals
are percentile intervals from a fixed seed, so the same scores give the same rows.
"""
from __future__ import annotations

import numpy as np
from scipy import stats

from bench.report.paired import BOOTSTRAP_SEED, CONFIDENCE, RESAMPLES


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean over every run x task (``scores``: runs x tasks)."""
    return float(stats.trim_mean(np.asarray(scores, dtype=float).ravel(), 0.25))


def stratified(scores: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` resamples (reps x runs x tasks): each task's runs redrawn with replacement, independently."""
    runs, tasks = scores.shape
    idx = rng.integers(0, runs, size=(reps, runs, tasks))
    return np.take_along_axis(np.broadcast_to(scores, (reps, runs, tasks)), idx, axis=1)


def _interval(values: np.ndarray, confidence: float) -> tuple[float, float]:
    tail = (1 - confidence) / 2
    lo, hi = np.quantile(values, [tail, 1 - tail])
    return float(lo), float(hi)


def iqm_interval(scores: np.ndarray, reps: int = RESAMPLES, seed: int = BOOTSTRAP_SEED,
                 confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """IQM with its stratified-bootstrap percentile interval."""
    scores = np.asarray(scores, dtype=float)
    draws = stratified(scores, reps, np.random.default_rng(seed)).reshape(reps, -1)
    return (iqm(scores), *_interval(stats.trim_mean(draws, 0.25, axis=1), confidence))


def improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 per task, averaged over tasks; vectorised over leading axes
    (``x``: ... x runs_x x tasks, ``y``: ... x runs_y x tasks)."""
    a, b = np.asarray(x, dtype=float)[..., :, None, :], np.asarray(y, dtype=float)[..., None, :, :]
    per_task = ((a > b) + 0.5 * (a == b)).mean(axis=(-3, -2))
    return per_task.mean(axis=-1)


def improvement_interval(x: np.ndarray, y: np.ndarray, reps: int = RESAMPLES, seed: int = BOOTSTRAP_SEED,
                         confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """The probability of improvement of X over Y with its stratified-bootstrap interval (both redrawn)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    rng = np.random.default_rng(seed)
    draws = improvement(stratified(x, reps, rng), stratified(y, reps, rng))
    return (float(improvement(x, y)), *_interval(draws, confidence))
