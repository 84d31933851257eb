"""Selection rules over a payoff matrix ``U[k, l]``: own policy k (rows) against opponent policy l (columns).

Small pure functions, tested on hand-made matrices. Ties break towards the lowest index (numpy's argmin/
argmax), so selections are deterministic.
"""
from __future__ import annotations

import numpy as np


def strongest_opponents(u: np.ndarray) -> np.ndarray:
    """For every own policy k, ``argmin_l U[k, l]``: the opponent that hurts it most (PATROL's targets)."""
    return np.asarray(u).argmin(axis=1)


def maximin(u: np.ndarray) -> tuple[int, int]:
    """``k* = argmax_k min_l U[k, l]`` (the most robust own policy) and ``l* = argmin_l U[k*, l]`` (its
    strongest adversary)."""
    u = np.asarray(u)
    k = int(u.min(axis=1).argmax())
    return k, int(u[k].argmin())


def maximin_value(u: np.ndarray) -> float:
    """``max_k min_l U[k, l]``: what the maximin policy guarantees against the opponent pool."""
    return float(np.asarray(u).min(axis=1).max())


def minimax(u: np.ndarray) -> tuple[int, int]:
    """``l_nu = argmin_l max_k U[k, l]`` (the opponent column that limits us most) and its strongest counter
    ``k_nu = argmax_k U[k, l_nu]``; returned as (k_nu, l_nu)."""
    u = np.asarray(u)
    l = int(u.max(axis=0).argmin())
    return int(u[:, l].argmax()), l


def mean_best(u: np.ndarray) -> int:
    """``argmax_k mean_l U[k, l]``: PATROL's output policy."""
    return int(np.asarray(u).mean(axis=1).argmax())


def maximin_member(u: np.ndarray) -> int:
    """The maximin policy's row, ``maximin(u)[0]``: MM-FATROL's output."""
    return maximin(u)[0]


OUTPUT_RULES = {"mean": mean_best, "maximin": maximin_member}
"""The output rules a defense can use; every run records the pair each rule selects, so a method's cost can
be judged under another method's rule without retraining (Table 1's "PATROL, maximin output" control)."""
