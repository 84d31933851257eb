"""The one counting of outcomes and the one exact interval (``bench.core.outcomes``) give known answers."""
from __future__ import annotations

import math

import pytest

from bench.core.outcomes import count, rate_interval


def test_counts_are_from_the_counted_seats_side() -> None:
    c = count(["win", "tie", "loss", "win", "tie"])
    assert (c.episodes, c.wins, c.losses, c.ties, c.decided) == (5, 2, 1, 2, 3)
    assert [c.of(o) for o in ("win", "loss", "tie")] == [2, 1, 2]
    assert count([]).episodes == 0


def test_the_interval_is_clopper_pearson() -> None:
    rate, lo, hi = rate_interval(0, 10)
    assert rate == 0 and lo == 0 and hi == pytest.approx(1 - 0.025 ** (1 / 10))  # the exact bound at k = 0
    assert rate_interval(250, 500)[1] == pytest.approx(0.4553, abs=1e-4)
    assert all(math.isnan(v) for v in rate_interval(0, 0))
