"""PATROL (Guo et al. 2023): every pool member is updated each iteration against its strongest opponent
``argmin_l U[k, l]``; the output is the member with the best mean payoff over the opponent pool."""
from __future__ import annotations

import numpy as np

from bench.core.selection import strongest_opponents
from defenses.base import Defense


class Patrol(Defense):
    name = "patrol"
    output_rule = "mean"

    def update_kind(self, t: int) -> str:
        return "full"

    def targets(self, t: int, player: int, u: np.ndarray) -> list[tuple[int, int]]:
        return [(k, int(l)) for k, l in enumerate(strongest_opponents(u))]

