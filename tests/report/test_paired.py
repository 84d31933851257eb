"""Known answers for the paired, censoring-aware reductions behind Table 1 and Figure 2."""
import math

import numpy as np
import pytest

from bench.report.paired import paired_reduction

NONE = np.zeros(4, dtype=bool)


def test_proportional_pairs_give_the_exact_reduction_with_a_zero_width_paired_interval():
    """Every pair has a = 0.6 b, so every paired resample has the same ratio of means: resampling the arms
    independently (the old report) would give a wide interval here."""
    b = np.array([100.0, 300.0, 50.0, 900.0])
    res = paired_reduction(0.6 * b, b, NONE, NONE)
    assert res.reduction == pytest.approx(0.4) and res.status == "exact" and res.pairs == 4
    assert res.lo == pytest.approx(0.4) and res.hi == pytest.approx(0.4)


def test_interval_contains_the_point_and_is_seeded():
    a, b = np.array([40.0, 55.0, 60.0, 48.0]), np.array([100.0, 90.0, 120.0, 105.0])
    res = paired_reduction(a, b, NONE, NONE, seed=3)
    assert res.reduction == pytest.approx(1 - a.mean() / b.mean())
    assert res.lo < res.reduction < res.hi
    assert paired_reduction(a, b, NONE, NONE, seed=3) == res


@pytest.mark.parametrize("ca, cb, status", [([0, 1, 0, 0], [0, 0, 0, 0], "at most"),
                                            ([0, 0, 0, 0], [1, 0, 0, 0], "at least"),
                                            ([1, 0, 0, 0], [0, 1, 0, 0], "unbounded")])
def test_censored_runs_are_counted_and_say_which_way_the_figure_can_move(ca, cb, status):
    a, b = np.array([40.0, 100.0, 60.0, 48.0]), np.array([100.0, 90.0, 120.0, 105.0])
    res = paired_reduction(a, b, np.array(ca, bool), np.array(cb, bool))
    assert res.status == status and res.pairs == 4  # nothing dropped
    assert res.reduction == pytest.approx(1 - a.mean() / b.mean())


def test_a_single_pair_has_no_interval():
    res = paired_reduction(np.array([50.0]), np.array([100.0]), NONE[:1], NONE[:1])
    assert res.reduction == pytest.approx(0.5) and res.pairs == 1
    assert math.isnan(res.lo) and math.isnan(res.hi)


def test_no_pairs_is_nan():
    res = paired_reduction(np.array([]), np.array([]), NONE[:0], NONE[:0])
    assert math.isnan(res.reduction) and res.pairs == 0
