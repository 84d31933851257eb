"""Known answers for rliable's estimators as ``bench.report.iqm`` computes them."""
import numpy as np
import pytest

from bench.report.iqm import improvement, improvement_interval, iqm, iqm_interval, stratified


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert iqm(np.arange(1, 9, dtype=float).reshape(4, 2)) == pytest.approx(4.5)  # mean of 3, 4, 5, 6


def test_the_bootstrap_is_stratified_by_task() -> None:
    """Each resampled task holds only that task's runs (a pooled redraw, the broken variant, would mix)."""
    scores = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]])
    draws = stratified(scores, 200, np.random.default_rng(0))
    assert set(np.unique(draws[:, :, 0])) <= {0.0, 1.0, 2.0} and set(np.unique(draws[:, :, 1])) <= {10.0, 11.0, 12.0}
    pooled = scores.ravel()[np.random.default_rng(0).integers(0, 6, size=(200, 3, 2))]
    assert not set(np.unique(pooled[:, :, 0])) <= {0.0, 1.0, 2.0}


def test_probability_of_improvement_known_answers() -> None:
    x, y = np.array([[0.9, 0.8], [0.7, 0.6]]), np.array([[0.1, 0.2], [0.3, 0.4]])
    assert improvement(x, y) == pytest.approx(1.0) and improvement(y, x) == pytest.approx(0.0)
    assert improvement(x, x) == pytest.approx(0.5)
    assert improvement(np.array([[1.0], [0.0]]), np.array([[0.5], [0.5]])) == pytest.approx(0.5)


def test_intervals_are_seeded_and_cover_the_estimate() -> None:
    scores = np.random.default_rng(3).random((6, 3))
    first, again = iqm_interval(scores), iqm_interval(scores)
    assert first == again and first[1] <= first[0] <= first[2]
    p, lo, hi = improvement_interval(scores, scores + 0.1)
    assert lo <= p <= hi and p < 0.5
