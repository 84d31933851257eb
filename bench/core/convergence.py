"""When a run stops (reference-free) and when it has converged (a measurement against the known answer).

Two different things live here, on purpose side by side so their difference is visible:

- ``StopRule`` decides when training ends. It reads only what a user without the answer has: the output
  pairs and their pool payoffs. So the exported victim is never chosen with the reference point.
- ``Criterion`` measures convergence to the reference point for the tables; it never stops a run.

A run has converged at the first iteration that completes ``patience`` consecutive iterations in which the
selected output pair lies within ``tol`` of the reference point, measured per coordinate as a fraction of
that player's domain half-width (for games with several reference points, the nearest one counts).
Exact exploitability is recorded beside the distance, because closeness is not robustness on games 6-7.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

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


STOP_RULES = ("stable", "budget")


@dataclass(frozen=True)
class StopRule:
    """``stable``: stop at the first iteration that completes ``patience`` iterations over which, for every
    recorded output rule and both players, the output policy's position (``Learner.position``) moved by at
    most ``tol`` (peak to peak). Where a learner has no position (MuJoCo), the output's pool value ``value``
    is judged instead, against the noise of its estimate: where the rows record its standard error from the
    episodes played (``value_se``, payoff cells of several episodes), it may move by at most ``noise`` times
    the largest standard error of the window (a stationary pool moves only by estimation noise, about 2.3
    standard errors peak to peak over 5 draws); rows without it fall back to ``tol`` times the largest payoff
    spread of the window. ``budget``: never stop early.

    A stop must be able to mean something: where ``resolution`` is set and the noise tolerance exceeds that
    fraction of the window's payoff span, the rule abstains (the window is not stable), because a pool whose
    values could drift by more than that between estimates would look as still as one that does not move. With
    ``small``'s 8-episode cells the standard errors are a large share of a MuJoCo game's payoff span, so the rule
    never stops a MuJoCo run there (figures: ``results/ysnp_stop_rule/README.md``); ``resolution=None`` is the
    rule without this check (runs made before it).

    Both output rules must be stable, so a run lasts long enough to judge it under either rule (the
    output-rule control of Table 1 is read from the same rows)."""

    kind: str = "stable"
    tol: float = 0.02
    patience: int = 20
    noise: float = 4.0
    resolution: float | None = None

    def fires(self, rows: Sequence[dict[str, Any]], rules: Sequence[str]) -> bool:
        """Whether the last row completes a stable window (the loop's per-iteration check)."""
        return self.kind != "budget" and len(rows) >= self.patience and self.is_stable(rows[-self.patience:], rules)

    def limit(self, window: Sequence[dict[str, Any]], key: str) -> float:
        """How far the pool value ``key`` may move over the window: ``noise`` standard errors, or ``tol`` of
        the payoff spread where no standard error is recorded; ``-inf`` where the rule abstains."""
        errors = [r.get(key.replace("_value_", "_value_se_")) for r in window]
        span = max(float(r.get("payoff_span", 0.0)) for r in window)
        if all(e is not None for e in errors):
            limit = self.noise * max(float(e) for e in errors)
            return -np.inf if self.resolution is not None and limit > self.resolution * span else limit
        return self.tol * span

    def abstains(self, window: Sequence[dict[str, Any]], rules: Sequence[str]) -> bool:
        """Whether the window is too noisy to judge (some pool value's tolerance exceeds ``resolution`` of the
        payoff span), so that it cannot be stable whatever the values did."""
        return any(self.limit(window, f"{rule}_value_{player}") == -np.inf for rule in rules for player in (0, 1)
                   if any(r.get(f"{rule}_pos_{player}") is None for r in window))

    def abstained(self, rows: Sequence[dict[str, Any]], rules: Sequence[str]) -> tuple[int, int]:
        """(windows the rule abstained on, windows it judged) over a run's rows: the summary's record of why a
        run that reached its budget did not stop."""
        windows = [rows[t - self.patience:t] for t in range(self.patience, len(rows) + 1)]
        return sum(self.abstains(w, rules) for w in windows), len(windows)

    def is_stable(self, window: Sequence[dict[str, Any]], rules: Sequence[str]) -> bool:
        for rule in rules:
            for player in (0, 1):
                pos = [r.get(f"{rule}_pos_{player}") for r in window]
                if all(p is not None for p in pos):
                    moved, limit = float(np.ptp(pos)), self.tol
                else:
                    key = f"{rule}_value_{player}"
                    moved, limit = float(np.ptp([r[key] for r in window])), self.limit(window, key)
                if not moved <= limit:
                    return False
        return True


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
