"""Formatting shared by every table view: the ``Table`` type, numbers, percentages, one paired-reduction cell, and
the cost columns and interval note that Table 1 and Table 2 share.

A cell says what its number is: a measured reduction carries its interval (from ``MIN_PAIRS`` pairs, method
named in the table's notes) or, below that, its per-seed values; a reduction fixed by the schedule's counting is
labelled as arithmetic, exact; a comparison between runs that never converged says so instead of a figure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from bench.report.paired import METHOD, MIN_PAIRS, split_values

LABELS = {"mmfatrol": "MM-FATROL", "patrol": "PATROL", "sp": "SP", "sp_a3c": "SP-A3C", "psro": "PSRO"}
DASH = "—"
ARITHMETIC = "schedule arithmetic at the convergence iteration"
NO_CONVERGENCE = "no convergence"
STATUS_MARKS = {"exact": "", "at most": "≤ ", "at least": "≥ ", "unbounded": "* "}


@dataclass(frozen=True)
class Table:
    """One table as the renderer writes it: formatted view (md/tex/html), numeric data (csv), the per-seed
    values behind it (``<stem>_seeds.csv``), caption, notes."""

    stem: str
    title: str
    view: pd.DataFrame
    data: pd.DataFrame
    caption: str
    notes: tuple[str, ...] = ()
    seeds: pd.DataFrame = field(default_factory=pd.DataFrame)


def label(defense: str) -> str:
    return LABELS.get(defense, defense.upper())


def isnan(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def fmt(value: Any) -> str:
    """Counts with thousands separators, small numbers with three significant digits, NaN as a dash."""
    if isnan(value):
        return DASH
    value = float(value)
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3g}"


def pm(mean: float, std: float) -> str:
    return DASH if isnan(mean) else f"{fmt(mean)} ± {fmt(std)}"


def pct(value: float) -> str:
    return DASH if isnan(value) else f"{value * 100:.1f}%"


def value_range(values: pd.Series, show=pct) -> str:
    """``12.0%–30.5%`` (or the one value), the span of a column as a reading of a figure states it."""
    lo, hi = float(values.min()), float(values.max())
    return show(lo) if lo == hi else f"{show(lo)}–{show(hi)}"


def interval(point: float, lo: float, hi: float) -> str:
    """``45.2% [40.1%, 50.3%]``: a point estimate with its interval."""
    return DASH if isnan(point) else f"{pct(point)} [{pct(lo)}, {pct(hi)}]"


def per_seed(values: list[float], show=pct) -> str:
    """``per seed: 24.3%, 26.5%``, or ``every seed`` where they are all equal."""
    if values and all(v == values[0] for v in values):
        return f"every seed ({len(values)})"
    return "per seed: " + ", ".join(show(v) for v in values)


def spread(point: float, lo: float, hi: float, values: list[float], show=pct) -> str:
    """A measured figure with its interval where there is one, else with its per-seed values."""
    if isnan(point):
        return DASH
    if not isnan(lo) and len(values) >= MIN_PAIRS:
        return f"{show(point)} [{show(lo)}, {show(hi)}]"
    return f"{show(point)} ({per_seed(values, show)})"


SAME_ITERATION = "same convergence iteration on every seed (exact)"
"""The label of an arithmetic figure that compares two readings of the same runs (the output-rule part)."""


def reduction_cell(rec: dict[str, Any], prefix: str, no_convergence: bool = False, arithmetic: bool = False,
                   exact_label: str = ARITHMETIC) -> str:
    """A paired reduction: ``no convergence``; or the schedule's arithmetic, exact; or the measured figure with
    its interval (from ``MIN_PAIRS`` pairs) or per-seed values. The mark says which way censored runs can move
    it (≤ only the first arm censored, ≥ only the second, * both)."""
    point = rec.get(prefix)
    if isnan(point):
        return DASH
    if no_convergence:
        return NO_CONVERGENCE
    mark = STATUS_MARKS[str(rec[f"{prefix}_status"])]
    if arithmetic:
        return f"{mark}{pct(point)}, {exact_label}"
    return mark + spread(point, rec[f"{prefix}_lo"], rec[f"{prefix}_hi"], split_values(rec.get(f"{prefix}_per_seed")))


def signed(value: float) -> str:
    return DASH if isnan(value) else f"{value:+.3g}"


COST_TITLES = {"iterations": "Iterations", "updates": "Policy updates", "train_samples": "Train samples",
               "eval_samples": "Eval samples", "wall_s": "Wall s"}
"""Every cost counter, in table order (train samples are in the CSV files only)."""
SHOWN_COSTS = ("iterations", "updates", "eval_samples", "wall_s")


def interval_note(resamples: int) -> str:
    return (f"Intervals: 95% {METHOD}, {resamples} resamples, seeded, drawn only from {MIN_PAIRS} or more pairs "
            f"and only where the values vary; below {MIN_PAIRS} pairs the per-seed values are printed instead "
            "(a percentile bootstrap over 2 pairs returns the two values themselves and covers about half the "
            "time). Per-seed values of every table are in its `_seeds.csv`.")
