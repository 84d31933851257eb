"""Known answers for the seed-level separation test behind the robustness ranks (and the published table)."""
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from bench.report.separation import (IDENTICAL, NOT_SEPARATED, NOT_TESTED, PAIRED_T, SEPARATED, UNCOMMITTED,
                                     WELCH, compare, detectable, family, holm, side, welch)


def _side(name: str, rates: list[float], episodes: int = 200, digests: list[str] | None = None):
    frame = pd.DataFrame({"victim_seed": range(len(rates)), "attacker_win": rates, "episodes": episodes,
                          "victim_digest": digests if digests is not None else [f"{name}{i}" for i in range(len(rates))]})
    return side(name, frame)


def test_welch_matches_scipy_and_its_interval() -> None:
    a, b = np.array([0.5, 0.6, 0.55, 0.7]), np.array([0.3, 0.45, 0.4])
    diff, p, lo, hi, _ = welch(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False)
    ci = ref.confidence_interval()
    assert float(p) == pytest.approx(ref.pvalue) and (float(lo), float(hi)) == pytest.approx((ci.low, ci.high))
    assert float(diff) == pytest.approx(a.mean() - b.mean())


def test_unpaired_defenses_use_welch_and_far_apart_rates_separate() -> None:
    res = family([compare(_side("sp", [0.7, 0.75, 0.72]), _side("patrol", [0.3, 0.32, 0.28]))])[0]
    assert res.test == WELCH and res.state == SEPARATED and 0 < res.lo < res.diff < res.hi


def test_patrol_and_mmfatrol_pair_by_seed() -> None:
    """A shared seed effect that swamps an unpaired test: the paired t on differences sees the constant +3."""
    base = [0.2, 0.5, 0.8, 0.35, 0.65]
    a, b = _side("mmfatrol", [r + 0.03 for r in base]), _side("patrol", base)
    res = compare(a, b)
    assert res.test == PAIRED_T and res.diff == pytest.approx(0.03) and res.p < 1e-6
    assert float(welch(a.rates.to_numpy(), b.rates.to_numpy())[1]) > 0.5  # unpaired, the same data separate nothing


def test_byte_identical_victims_are_not_tested_and_absent_weights_are_said() -> None:
    same = ["h0", "h1", "h2"]
    res = compare(_side("mmfatrol", [0.4, 0.5, 0.6], digests=same), _side("patrol", [0.4, 0.5, 0.6], digests=same))
    assert res.state == IDENTICAL and not res.tested
    missing = compare(_side("mmfatrol", [0.4, 0.5, 0.6], digests=["", "", ""]), _side("patrol", [0.4, 0.5, 0.7]))
    assert missing.note == UNCOMMITTED and missing.tested


def test_too_few_seeds_make_no_test_and_no_verdict() -> None:
    res = family([compare(_side("sp", [0.9, 0.9]), _side("patrol", [0.1, 0.1]))])[0]
    assert res.state == NOT_TESTED and math.isnan(res.p) and math.isnan(res.p_holm)


def test_holm_known_answer_and_family_verdicts() -> None:
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.2, 0.01]) == pytest.approx([0.2, 0.02])
    near = [0.5, 0.52, 0.49, 0.51, 0.5]
    tests = family([compare(_side("sp", [0.9, 0.92, 0.88]), _side("patrol", [0.1, 0.12, 0.08])),
                    compare(_side("sp", near), _side("psro", near))])
    assert [t.state for t in tests] == [SEPARATED, NOT_SEPARATED]


def test_detectable_difference_known_answer() -> None:
    """SD 6.5 points a seed at 10 seeds a side: (t_0.975 + t_0.8) x SE with Welch's df = 18."""
    se = math.sqrt(2 * 0.065 ** 2 / 10)
    expected = (stats.t.ppf(0.975, 18) + stats.t.ppf(0.8, 18)) * se
    assert detectable(0.065 ** 2, 10, 0.065 ** 2, 10, 18) == pytest.approx(expected)
    assert 0.085 < expected < 0.09  # about 9 points: the "10 seeds to detect 10 points"
