"""The MuJoCo family's verdict lines on the report's index: counts per comparison state, and each pre-registered
hypothesis with a warning while it has fewer seeds than registered (a check that fails when the warning or a
state is dropped)."""
from __future__ import annotations

import pandas as pd

from bench.report.mujoco.preregistered import REGISTERED_SEEDS
from bench.report.mujoco.render import comparison_verdicts, hypothesis_verdicts


def test_comparison_verdicts_count_every_state() -> None:
    frame = pd.DataFrame({"state": ["not separated", "not separated", "separated", "not tested (n < 3)"]})
    (line,) = comparison_verdicts(frame)
    assert line.startswith("4 defense pairs compared (2 not separated, 1 separated, 1 not tested (n < 3))")
    assert comparison_verdicts(pd.DataFrame()) == ()


def test_hypothesis_verdicts_say_when_the_registered_seeds_are_not_reached() -> None:
    rows = pd.DataFrame([{"hypothesis": "H1", "action_mode": "sampled", "seeds": 3, "verdict": "supported",
                          "estimate": 0.175},
                         {"hypothesis": "H3", "action_mode": "mean", "seeds": REGISTERED_SEEDS,
                          "verdict": "inconclusive", "estimate": -0.025}])
    early, full = hypothesis_verdicts(rows)
    assert early == ("H1 (sampled actions, 3 seeds): supported, estimate +17.5 points; not yet the registered "
                     f"test ({REGISTERED_SEEDS} seeds).")
    assert full == f"H3 (mean actions, {REGISTERED_SEEDS} seeds): inconclusive, estimate -2.5 points."


def test_a_hypothesis_without_seeds_has_no_estimate() -> None:
    """No seed, no estimate: the line says so instead of printing nan."""
    rows = pd.DataFrame([{"hypothesis": "H3", "action_mode": "mean", "seeds": 0, "verdict": "inconclusive",
                          "estimate": float("nan")}])
    (line,) = hypothesis_verdicts(rows)
    assert "no estimate" in line and "nan" not in line


def test_a_figure_and_its_table_get_one_link() -> None:
    """The aggregates figure and table share the anchor ``aggregates_mujoco``: the family list links it once
    (the broken variant, a list of figures plus tables, links it twice)."""
    from bench.report.fmt import Table
    from bench.report.html import families_html
    from bench.report.page import Page

    table = Table("aggregates_mujoco", "Aggregates", pd.DataFrame(), pd.DataFrame(), "")
    page = Page("mujoco", tables=(table,), figures={"aggregates_mujoco": []}, titles={"aggregates_mujoco": "Aggregates"})
    assert families_html([page]).count("#aggregates_mujoco") == 1
