"""Counting a seat's episode outcomes and the exact interval of a rate: the one place every measure takes them.

Outcomes are ``PlayResult.outcomes_of(seat)``'s words, from the counted seat's side. A tie is what that seat
neither won nor lost, so in the Sumo games a fall before contact is the faller's loss and the other seat's tie,
not its win: two seats' wins need not add up with the ties to the episodes. Rates carry the exact
(Clopper-Pearson) interval, ``scipy.stats.binomtest(k, n).proportion_ci``, because the counts are small enough
(tens to hundreds of episodes) for a normal approximation to leave [0, 1] or cover too little.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

WIN, LOSS, TIE = "win", "loss", "tie"
OUTCOMES = (WIN, LOSS, TIE)
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Counts:
    """One seat's episodes and how many of them it won, lost and tied."""

    episodes: int
    wins: int
    losses: int
    ties: int

    @property
    def decided(self) -> int:
        """Episodes the seat won or lost."""
        return self.wins + self.losses

    def of(self, outcome: str) -> int:
        """The count of ``outcome`` (``win``, ``loss`` or ``tie``)."""
        return {WIN: self.wins, LOSS: self.losses, TIE: self.ties}[outcome]


def count(outcomes: Iterable[str]) -> Counts:
    """``outcomes`` of one seat (``PlayResult.outcomes_of``), counted."""
    seen = list(outcomes)
    return Counts(len(seen), seen.count(WIN), seen.count(LOSS), seen.count(TIE))


def rate_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """``k / n`` with its exact (Clopper-Pearson) interval; NaNs for ``n = 0``."""
    from scipy.stats import binomtest

    if n <= 0:
        return math.nan, math.nan, math.nan
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence)
    return k / n, float(ci.low), float(ci.high)
