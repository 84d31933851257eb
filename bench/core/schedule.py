"""MM-FATROL's update windows and the seed paper's Theorem 1 cost bound.

Window ``w = t // c`` allows ``j_w = min(w * a, m)`` minimax updates per cycle; inside a window the
iterations cycle, restarting at the window's start: one full update, then ``j_w`` minimax updates. So window
0 is pure PATROL and, in the stable phase, one iteration in ``m + 1`` is a full update.
"""
from __future__ import annotations

import math

FULL, MINIMAX = "full", "minimax"


def minimax_per_cycle(t: int, c: int, a: int, m: int | None) -> int:
    """``j_w`` for the window that contains iteration ``t`` (``m=None``: no speed limit)."""
    j = (t // c) * a
    return j if m is None else min(j, m)


def update_kind(t: int, c: int, a: int, m: int | None) -> str:
    """``full`` or ``minimax`` for iteration ``t`` (counted from 0)."""
    cycle = 1 + minimax_per_cycle(t, c, a, m)
    return FULL if (t % c) % cycle == 0 else MINIMAX


def policy_updates(t: int, c: int, a: int, m: int | None, k: int) -> int:
    """Policy updates that iteration ``t`` costs: 2K for a full update, 2 for a minimax one."""
    return 2 * k if update_kind(t, c, a, m) == FULL else 2


def theorem1_bound(c: int, a: int, m: int, k: int, r: float, n: float) -> float:
    """The seed's lower bound on MM-FATROL's cost reduction against PATROL (Theorem 1), for MM-FATROL
    converging in ``r`` iterations and PATROL in ``n``; it needs a finite speed limit ``m``."""
    num = c * (m + a) * ((k + 2) * m + 2 * k) + 2 * (a * r - m * c) * (m + k)
    return 1 - num / (2 * k * a * n * (m + 1))


def acceleration_full_updates(c: int, a: int, m: int) -> int:
    """Exact number of full updates in the acceleration phase (the windows 0..m/a), ``sum ceil(c/(1+ia))``;
    the appendix bounds ``sum c/(1+ia)`` by inequality (1)."""
    return sum(math.ceil(c / (1 + i * a)) for i in range(m // a + 1))


def schedule_updates(r: float, c: int, a: int, m: int | None, k: int) -> float:
    """Policy updates MM-FATROL's schedule spends in its first ``r`` iterations, counted exactly (linear
    between whole iterations, so a mean iteration count can be plugged in)."""
    whole = int(math.floor(r))
    total = float(sum(policy_updates(t, c, a, m, k) for t in range(whole)))
    return total + (r - whole) * policy_updates(whole, c, a, m, k)


def schedule_reduction(c: int, a: int, m: int | None, k: int, r: float, n: float) -> float:
    """The reduction the schedule itself implies when MM-FATROL takes ``r`` iterations and PATROL ``n``:
    ``1 - schedule_updates(r) / (2 K n)``; what Theorem 1 tries to bound from below."""
    return 1.0 - schedule_updates(r, c, a, m, k) / (2 * k * n)
