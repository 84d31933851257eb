"""The one convergence criterion, applied identically to every defense (Tables 1 and 2 compare costs to it).

A run has converged at the first iteration that completes ``patience`` consecutive iterations in which the
selected output pair lies within ``tol`` of the reference point, measured per coordinate as a fraction of
that player's domain half-width (for games with several reference points, the nearest one counts).
Exact exploitability is recorded beside the distance, because closeness is not robustness on games 6-7.
"""
from __future__ import annotations

from dataclasses import dataclass

from bench.core import exploit
from games.euclidean import FunctionGame, function_game


@dataclass(frozen=True)
class Criterion:
    """``tol`` as a fraction of the half-width, over ``patience`` consecutive iterations."""

    tol: float = 0.05
    patience: int = 10

    def converged_at(self, in_tol: list[bool]) -> int | None:
        """Index of the iteration at which the streak first reaches ``patience``; None if never."""
        streak = 0
        for i, ok in enumerate(in_tol):
            streak = streak + 1 if ok else 0
            if streak >= self.patience:
                return i
        return None


class EuclideanScorer:
    """Distance to the reference point and exact exploitability of a pair of output actions."""

    def __init__(self, game_kwargs: dict) -> None:
        self.definition: FunctionGame = function_game(**game_kwargs)
        self.x_points, self.y_points = exploit.reference_points(self.definition)

    def distance(self, x: float, y: float) -> float:
        """Max over the two coordinates of |action - nearest reference| / half-width."""
        d = self.definition
        hx, hy = (d.x_domain[1] - d.x_domain[0]) / 2, (d.y_domain[1] - d.y_domain[0]) / 2
        dx = min(abs(x - p) for p in self.x_points) / hx
        dy = min(abs(y - p) for p in self.y_points) / hy
        return max(dx, dy)

    def score(self, x: float, y: float) -> dict[str, float]:
        """Metric columns for the selected pair."""
        return {
            "distance": self.distance(x, y),
            "gap_x": exploit.gap(self.definition, 0, x),
            "gap_y": exploit.gap(self.definition, 1, y),
        }
