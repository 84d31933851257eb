"""Known answers for the pre-registered hypotheses' tests (``bench.report.hypotheses``) and their table."""
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from bench.report.hypotheses import (INCONCLUSIVE, REJECTED, SUPPORTED, equivalence, non_inferiority, superiority,
                                     versus_reference)
from bench.report.mujoco.preregistered import ADVERSARY, EACH, GAME, verdicts

ALPHA = 0.0125


def test_versus_reference_is_welch_with_the_reference_as_its_episodes() -> None:
    """The zoo victim as 200 0/1 outcomes in Welch's t: the same difference and (to the ddof of a Bernoulli
    variance) the same one-sided p."""
    rates = np.array([0.745, 0.62, 0.72])
    est, se, df = versus_reference(rates, 104, 200)
    ref = stats.ttest_ind(rates, np.r_[np.ones(104), np.zeros(96)], equal_var=False, alternative="greater")
    assert est == pytest.approx(0.175)
    assert stats.t.sf(est / se, df) == pytest.approx(ref.pvalue, rel=0.02)


def test_the_references_noise_is_counted() -> None:
    """Seeds tightly at +6 points over a 200-episode reference: exact reference (broken: its noise ignored)
    would call it supported; counting the reference's binomial noise leaves it inconclusive."""
    rates = np.array([0.56, 0.561, 0.559, 0.56, 0.56])
    assert superiority(rates, 100, 200, ALPHA).verdict == INCONCLUSIVE
    assert superiority(rates, 100_000, 200_000, ALPHA).verdict == SUPPORTED  # a near-exact reference


def test_superiority_verdicts() -> None:
    assert superiority(np.array([0.7, 0.72, 0.68, 0.71, 0.69]), 100, 200, ALPHA).verdict == SUPPORTED
    assert superiority(np.array([0.3, 0.32, 0.28, 0.31, 0.29]), 100, 200, ALPHA).verdict == REJECTED
    res = superiority(np.array([0.4, 0.7, 0.5]), 100, 200, ALPHA)
    assert res.verdict == INCONCLUSIVE and res.lo < res.estimate < res.hi


def test_non_inferiority_verdicts_at_the_margin() -> None:
    tight = np.array([0.51, 0.515, 0.505, 0.51, 0.51, 0.512, 0.508, 0.51, 0.509, 0.511])
    assert non_inferiority(tight, 10_000, 20_000, 0.05, ALPHA).verdict == SUPPORTED  # +1 point, tight
    assert non_inferiority(tight + 0.2, 10_000, 20_000, 0.05, ALPHA).verdict == REJECTED  # +21 points
    assert non_inferiority(tight, 100, 200, 0.05, ALPHA).verdict == INCONCLUSIVE  # the reference's noise > margin


def test_tost_equivalence_verdicts() -> None:
    assert equivalence(np.array([0.01, -0.01, 0.0, 0.005, -0.005]), 0.05, ALPHA).verdict == SUPPORTED
    assert equivalence(np.array([0.3, 0.31, 0.29, 0.3, 0.3]), 0.05, ALPHA).verdict == REJECTED
    assert equivalence(np.array([0.1, -0.2, 0.15]), 0.05, ALPHA).verdict == INCONCLUSIVE
    same = equivalence(np.zeros(3), 0.05, ALPHA)  # byte-identical victims: the difference is exactly 0
    assert same.verdict == SUPPORTED and same.lo == same.hi == 0


def _rows(defense: str, rates: list[float], mode: str = "sampled") -> list[dict]:
    return [{"game": GAME, "adversary": ADVERSARY, "defense": defense, "victim_seed": s, "action_mode": mode,
             "adversary_rate": r, "adversary_wins": round(200 * r), "episodes": 200} for s, r in enumerate(rates)]


def test_the_verdict_table_per_mode_and_its_correction() -> None:
    frame = pd.DataFrame(_rows("zoo", [0.52]) + _rows("sp", [0.745, 0.62, 0.72]) + _rows("patrol", [0.64, 0.57, 0.495])
                         + _rows("mmfatrol", [0.62, 0.5, 0.66]))
    out = verdicts(frame).set_index("hypothesis")
    assert list(out.index) == ["H1", "H2 (PATROL)", "H2 (MM-FATROL)", "H3"] and (out["alpha"] == EACH).all()
    assert out.loc["H1", "estimate"] == pytest.approx(0.175) and out.loc["H3", "seeds"] == 3
    assert verdicts(frame[frame["defense"] != "zoo"]).empty  # no reference, no test
