"""The separation test's false-positive rate, simulated where no difference exists: at 5 and 10 victim seeds a
side, a between-seed SD of 0 and 6.5 points and 200 episodes per seed (binomial around a common true rate drawn
from 0.3-0.5), 2,000 experiments per setting, the rate of p < 0.05 must lie in [3%, 7%] (too few false
positives wastes power, too many invents effects). The two-stage (hierarchical) bootstrap it replaced is kept
here, compact, as the reference that fails the same check."""
import numpy as np
import pytest

from bench.report.separation import ALPHA, MIN_SEEDS, paired, welch

EPISODES = 200
EXPERIMENTS = 2000
SETTINGS = [(5, 0.0), (5, 0.065), (10, 0.0), (10, 0.065)]
SMALLEST = [(MIN_SEEDS, 0.0), (MIN_SEEDS, 0.065)]
"""The fewest seeds a table tests at: the t-tests hold the band there too."""
BAND = (0.03, 0.07)


def _rates(rng: np.random.Generator, true: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Per-seed observed rates: binomial over EPISODES around each seed's true rate (clipped to [0, 1])."""
    return rng.binomial(EPISODES, np.clip(true, 0.0, 1.0), size=shape) / EPISODES


def _null(seeds: int, sd: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Two defenses with no difference: experiments x seeds rates each, the seeds' true rates spread by ``sd``."""
    common = rng.uniform(0.3, 0.5, size=(EXPERIMENTS, 1))
    shape = (EXPERIMENTS, seeds)
    a = _rates(rng, common + sd * rng.standard_normal(shape), shape)
    return a, _rates(rng, common + sd * rng.standard_normal(shape), shape)


def _paired_null(seeds: int, sd: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Two defenses sharing each seed's start: a common seed effect (``sd``) plus each defense's own half."""
    common = rng.uniform(0.3, 0.5, size=(EXPERIMENTS, 1))
    shape = (EXPERIMENTS, seeds)
    shared = common + sd * rng.standard_normal(shape)
    a = _rates(rng, shared + sd / 2 * rng.standard_normal(shape), shape)
    return a, _rates(rng, shared + sd / 2 * rng.standard_normal(shape), shape)


def hierarchical_rejects(a: np.ndarray, b: np.ndarray, rng: np.random.Generator, resamples: int = 400) -> np.ndarray:
    """The replaced method, vectorised over experiments: redraw victim seeds with replacement, then each drawn
    seed's episodes binomially at its observed rate; separated where the 95% percentile interval of the
    difference of means excludes 0."""
    def draw(rates: np.ndarray) -> np.ndarray:
        idx = rng.integers(0, rates.shape[1], size=(rates.shape[0], resamples, rates.shape[1]))
        picked = np.take_along_axis(rates[:, None, :], idx, axis=2)
        return (rng.binomial(EPISODES, picked) / EPISODES).mean(axis=2)
    d = draw(a) - draw(b)
    lo, hi = np.quantile(d, [0.025, 0.975], axis=1)
    return (lo > 0) | (hi < 0)


@pytest.mark.parametrize(("seeds", "sd"), SETTINGS + SMALLEST)
def test_welch_holds_the_nominal_false_positive_rate(seeds: int, sd: float) -> None:
    a, b = _null(seeds, sd, np.random.default_rng(seeds * 100 + int(sd * 1000)))
    rate = float((welch(a, b)[1] < ALPHA).mean())
    assert BAND[0] <= rate <= BAND[1], rate


@pytest.mark.parametrize(("seeds", "sd"), SETTINGS + SMALLEST)
def test_paired_t_holds_the_nominal_false_positive_rate(seeds: int, sd: float) -> None:
    a, b = _paired_null(seeds, sd, np.random.default_rng(7 + seeds * 100 + int(sd * 1000)))
    rate = float((paired(a - b)[1] < ALPHA).mean())
    assert BAND[0] <= rate <= BAND[1], rate


def test_the_replaced_hierarchical_bootstrap_fails_the_same_check() -> None:
    """Its episode redraw counts episode noise twice (too few false positives with no seed variance) and its
    percentile interval over 5 seeds is too narrow (too many with seed variance): outside the band somewhere."""
    rates = {}
    for seeds, sd in SETTINGS[:2]:
        rng = np.random.default_rng(seeds * 100 + int(sd * 1000))
        a, b = _null(seeds, sd, rng)
        rates[(seeds, sd)] = float(hierarchical_rejects(a[:1000], b[:1000], rng).mean())
    assert any(not BAND[0] <= r <= BAND[1] for r in rates.values()), rates
