"""Known answers for the selection rules on hand-made payoff matrices."""
import numpy as np

from bench.core.selection import maximin, maximin_value, mean_best, minimax, strongest_opponents

# Rows: own policies; columns: opponent policies.
U = np.array([
    [3.0, -1.0, 2.0],   # row min -1 (col 1), mean 4/3
    [0.0, 1.0, 0.5],    # row min 0 (col 0), mean 0.5  -> maximin row
    [5.0, 4.0, -2.0],   # row min -2 (col 2), mean 7/3 -> mean-best row
])


def test_strongest_opponents_are_row_argmins():
    assert strongest_opponents(U).tolist() == [1, 0, 2]


def test_maximin_picks_the_most_robust_row_and_its_adversary():
    assert maximin(U) == (1, 0)
    assert maximin_value(U) == 0.0


def test_minimax_column_and_its_counter():
    # column maxima: 5, 4, 2 -> column 2 limits us most; its best counter is row 0 (2.0)
    assert minimax(U) == (0, 2)


def test_mean_best_differs_from_maximin():
    assert mean_best(U) == 2


def test_zero_sum_minimax_of_the_other_player_equals_its_own_maximin():
    # In a zero-sum game player 1's matrix is -U^T: its maximin equals player 0's minimax column.
    k1, l1 = maximin(-U.T)
    k_nu, l_nu = minimax(U)
    assert (k1, l1) == (l_nu, k_nu)


def test_ties_break_to_the_lowest_index():
    assert maximin(np.zeros((3, 3))) == (0, 0)
    assert mean_best(np.ones((2, 2))) == 0
