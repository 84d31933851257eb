"""Meta-solvers of PSRO on hand-made matrix games with known equilibria."""
import numpy as np
import pytest

from bench.core import metasolver
from bench.core.errors import BenchError

RPS = np.array([[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])  # row player's payoff


def zero_sum(u0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pair (U^0, U^1) of a zero-sum game, U^1 with player 1's own strategies as rows."""
    return u0, -u0.T


def test_rock_paper_scissors_is_uniform_with_value_zero():
    s0, s1 = metasolver.nash(*zero_sum(RPS))
    assert s0 == pytest.approx(np.full(3, 1 / 3), abs=1e-9)
    assert s1 == pytest.approx(np.full(3, 1 / 3), abs=1e-9)
    assert metasolver.maximin_mixture(RPS)[1] == pytest.approx(0.0, abs=1e-9)
    assert metasolver.nashconv(*zero_sum(RPS), s0, s1) == pytest.approx(0.0, abs=1e-9)


def test_matching_pennies_is_half_half_and_scaling_does_not_matter():
    pennies = np.array([[1.0, -1.0], [-1.0, 1.0]])
    for scale, shift in ((1.0, 0.0), (1e8, -3e8)):
        s0, s1 = metasolver.nash(*zero_sum(scale * pennies + shift))
        assert s0 == pytest.approx([0.5, 0.5], abs=1e-9) and s1 == pytest.approx([0.5, 0.5], abs=1e-9)


def test_skewed_game_has_its_closed_form_equilibrium():
    # [[3, -1], [-2, 1]]: row mixes p with 3p - 2(1-p) = -p + (1-p) -> p = 3/7; value 1/7
    u = np.array([[3.0, -1.0], [-2.0, 1.0]])
    s0, s1 = metasolver.nash(*zero_sum(u))
    assert s0 == pytest.approx([3 / 7, 4 / 7], abs=1e-9)
    assert s1 == pytest.approx([2 / 7, 5 / 7], abs=1e-9)  # column q: 3q - (1-q) = -2q + (1-q)
    assert metasolver.maximin_mixture(u)[1] == pytest.approx(1 / 7, abs=1e-9)


def test_dominated_strategies_get_no_weight():
    # row 2 is strictly dominated by row 0; column 1 is dominated for the minimising column player
    u = np.array([[2.0, 3.0, 0.0], [0.0, 4.0, 2.0], [1.0, 2.0, -1.0]])
    s0, s1 = metasolver.nash(*zero_sum(u))
    assert s0[2] == pytest.approx(0.0, abs=1e-9) and s1[1] == pytest.approx(0.0, abs=1e-9)
    assert s0 == pytest.approx([0.5, 0.5, 0.0], abs=1e-9) and s1 == pytest.approx([0.5, 0.0, 0.5], abs=1e-9)


def test_pure_saddle_point_is_found():
    u = np.array([[1.0, 2.0], [0.0, -1.0]])  # row 0 dominates; column 0 is the best reply
    s0, s1 = metasolver.nash(*zero_sum(u))
    assert s0 == pytest.approx([1.0, 0.0]) and s1 == pytest.approx([1.0, 0.0])


def test_rectangular_and_constant_matrices():
    s0, s1 = metasolver.nash(np.zeros((3, 2)), np.zeros((2, 3)))
    assert s0 == pytest.approx(np.full(3, 1 / 3)) and s1 == pytest.approx([0.5, 0.5])
    s0, s1 = metasolver.nash(*zero_sum(np.array([[1.0, 0.0, 0.5]])))
    assert s0 == pytest.approx([1.0]) and s1 == pytest.approx([0.0, 1.0, 0.0])


def test_uniform_and_last():
    u0, u1 = zero_sum(np.arange(6.0).reshape(2, 3))
    assert [list(s) for s in metasolver.uniform(u0, u1)] == [[0.5, 0.5], [1 / 3, 1 / 3, 1 / 3]]
    assert [list(s) for s in metasolver.last(u0, u1)] == [[0.0, 1.0], [0.0, 0.0, 1.0]]


def test_nashconv_of_a_pure_profile_in_rps():
    # both play rock: each gains 1 by switching to paper
    assert metasolver.nashconv(*zero_sum(RPS), np.eye(3)[0], np.eye(3)[0]) == pytest.approx(2.0)


def test_bad_input_is_one_line():
    with pytest.raises(BenchError, match="unknown meta-solver 'nahs'; valid: nash, uniform, last"):
        metasolver.get("nahs")
    with pytest.raises(BenchError, match="non-finite"):
        metasolver.nash(np.array([[np.nan]]), np.array([[0.0]]))
    with pytest.raises(BenchError, match="do not match"):
        metasolver.nashconv(RPS, RPS, np.ones(2) / 2, np.ones(3) / 3)
