"""Table views of the Euclidean tables: Table 1 (costs and reductions), robustness, and Figure 2's data.

Each view formats ``bench.report.euclidean.aggregate``'s numeric rows; it computes no statistic. Every cell says
what its number is (``bench.report.fmt``): measured with its interval or per-seed values, schedule arithmetic
(exact), or no convergence. Wide tables are split so that each fits a 1,400-px window; every column is in the
CSV.
"""
from __future__ import annotations

import math
from typing import Any

import pandas as pd

from bench.report.euclidean import psro
from bench.report.euclidean.aggregate import ARMS, EuclideanAggregates
from bench.report.euclidean.curves import MAIN_K
from bench.report.fmt import (ARITHMETIC, COST_TITLES, DASH, NO_CONVERGENCE, SAME_ITERATION, SHOWN_COSTS, Table, fmt,
                              interval_note, label, pct, pm, reduction_cell, signed, spread)
from bench.report.paired import RESAMPLES, split_values

ARM_LABELS = {"patrol": "PATROL", "patrol_maximin": "PATROL, maximin output (control)", "mmfatrol": "MM-FATROL"}


def criterion_caption(criteria: list[tuple[float, int]]) -> str:
    """The convergence criterion every cost is measured to, in words, as the runs configured it."""
    if not criteria:
        return "Convergence criterion: not recorded in the runs."
    parts = [f"within {tol * 100:g}% of the domain half-width for {patience} consecutive iterations"
             for tol, patience in criteria]
    return "Convergence criterion: " + "; ".join(parts) + "."


# -- Table 1 -------------------------------------------------------------------------------------------
def _no_convergence(rec: dict[str, Any], name: str) -> bool:
    return bool(rec.get(f"{name}_no_convergence"))


def cost_cell(rec: dict[str, Any], arm: str, cost: str) -> str:
    """Mean ± std over every seed; ``≥`` where unconverged runs (counted where they ended) are in the mean, and
    ``at run end`` where most of the arm's runs never converged (no cost to convergence exists)."""
    converged, seeds = rec[f"{arm}_converged"], rec[f"{arm}_seeds"]
    text = pm(rec[f"{arm}_{cost}_mean"], rec[f"{arm}_{cost}_std"])
    if converged < 0.5 * seeds:
        return f"{text} at run end"
    return ("≥ " if converged < seeds else "") + text


def table1_costs(agg: EuclideanAggregates) -> Table:
    t1 = agg.table1
    lines = [{"Game": rec["game"], "Method": ARM_LABELS[arm],
              "Converged": f"{rec[f'{arm}_converged']}/{rec[f'{arm}_seeds']}",
              **{COST_TITLES[c]: cost_cell(rec, arm, c) for c in SHOWN_COSTS}}
             for rec in t1.to_dict("records") for arm in ARMS]
    k = int(t1["K"].iloc[0]) if len(t1) else MAIN_K
    notes = ("Convergence of each arm is judged on the pair its output rule selects: PATROL on its mean-best "
             "member, the control on PATROL's maximin member (same runs, no retraining), MM-FATROL on its maximin "
             "member. Runs end by the reference-free stop rule or their budget; convergence is measured, never "
             "acted on.",
             "Costs: mean ± std over every seed, to the iteration that completes the convergence streak. A run "
             "that never converged counts at its end (≥: such runs are in the mean); 'at run end': most runs of "
             "the arm never converged, so these are the costs the stop rule or budget let it spend, not costs to "
             "convergence. Train samples: in the CSV.")
    return Table("table1", f"Table 1: cost to convergence, PATROL, its maximin-output control, and MM-FATROL "
                 f"(K = {k})", pd.DataFrame(lines), t1, criterion_caption(agg.criteria), notes,
                 agg.seeds.get("table1", pd.DataFrame()))


def iterations_cell(rec: dict[str, Any]) -> str:
    """MM-FATROL's iterations to convergence minus its control's, paired by seed (the measured thing)."""
    values = split_values(rec.get("iterations_diff_per_seed"))
    if not values:
        return DASH
    if all(v == 0 for v in values):
        return f"0 on every pair ({len(values)})"
    return spread(rec["iterations_diff"], rec["iterations_diff_lo"], rec["iterations_diff_hi"], values, signed)


def theorem_cell(rec: dict[str, Any]) -> str:
    if rec["m_unrestricted"]:
        return "n/a (m unrestricted)"
    if math.isnan(rec["theorem1_bound"]):
        return DASH
    inside = rec["theorem1_r"] < (rec["m"] / rec["a"] + 1) * rec["c"]
    return pct(rec["theorem1_bound"]) + ("‡" if inside else "") + ("" if rec["divides"] else "§")


def _reduction_line(rec: dict[str, Any]) -> dict[str, str]:
    cell = lambda name, cost: reduction_cell(rec, f"{name}_{cost}", _no_convergence(rec, name),  # noqa: E731
                                             bool(rec.get(f"{name}_{cost}_arithmetic")),
                                             SAME_ITERATION if name == "output_rule" else ARITHMETIC)
    return {"Game": rec["game"], "Iterations, MM-FATROL − control (paired)": iterations_cell(rec),
            "Total (updates)": cell("total", "updates"), "Output-rule part (updates)": cell("output_rule", "updates"),
            "Schedule part (updates)": cell("schedule", "updates"), "Schedule part (wall s)": cell("schedule", "wall_s"),
            "Theorem 1 bound": theorem_cell(rec) if not _no_convergence(rec, "schedule") else DASH,
            "Seed reports": str(rec["seed_reported"])}


def arithmetic_sentence(frame: pd.DataFrame, what: str = "games") -> str:
    """The finding in one plain sentence, counted from the rows: where MM-FATROL converged on its control's
    iteration in every pair, its schedule part is arithmetic, not a measured speed-up."""
    if frame.empty:
        return ""
    same = [str(r["game"]) + (f" (K = {r['K']})" if what == "points" else "") for r in frame.to_dict("records")
            if r.get("schedule_updates_arithmetic") and not r.get("schedule_no_convergence")]
    if not same:
        return "MM-FATROL's convergence iteration differed from its control's in some pair everywhere."
    return (f"MM-FATROL converged on exactly the same iteration as its control (PATROL judged by its maximin "
            f"member) in every pair on {len(same)} of {len(frame)} {what} ({', '.join(same)}): there its schedule "
            f"part is the {ARITHMETIC}, counted exactly, not a measured speed-up.")


def table1_reductions(agg: EuclideanAggregates) -> Table:
    t1 = agg.table1
    resamples = int(t1["bootstrap_resamples"].iloc[0]) if len(t1) else RESAMPLES
    notes = [
        "Reductions are paired by seed: 1 − mean(a) / mean(b) over pairs. Total = MM-FATROL vs PATROL; "
        "output-rule part = control vs PATROL (same runs, other output rule); schedule part = MM-FATROL vs control. "
        "Marks: ≤ only the first arm has unconverged runs (the true reduction is at most this), ≥ only the second, "
        "* both.",
        f"'{ARITHMETIC}': both arms converged on the same iteration in every pair, so the update reduction is what "
        "the schedule's counting gives there, exact, with no interval. "
        f"'{SAME_ITERATION}' (output-rule part): PATROL's two outputs converged on the same iteration, so the two "
        "readings of the same runs cost the same. "
        f"'{NO_CONVERGENCE}': an arm converged in fewer than half of its seeds; its costs are at run end (Table 1), "
        "and a ratio of such costs is not a reduction to convergence.",
        interval_note(resamples),
        "Theorem 1 bound: the seed's lower bound with the runs' c, a, m, K, r = mean MM-FATROL iterations and "
        "n = mean control iterations; n/a where m is unrestricted. ‡: MM-FATROL converged inside its acceleration "
        "phase, (m/a + 1) c iterations, where the bound is not informative. §: (m + 1) does not divide c, and the "
        "bound can exceed the truth. Seed reports: the seed paper's range, quoted, not computed.",
    ]
    return Table("table1_reductions", "Table 1 (reductions): what MM-FATROL's cost to convergence saves, and why",
                 pd.DataFrame([_reduction_line(r) for r in t1.to_dict("records")]), t1,
                 arithmetic_sentence(t1), tuple(notes), agg.seeds.get("table1", pd.DataFrame()))


# -- robustness and Figure 2's data ------------------------------------------------------------------------
def robustness_table(agg: EuclideanAggregates) -> Table:
    rows = [{"Game": r["game"], "Defense": label(r["defense"]), "Seeds": str(r["seeds"]),
             "gap_x (player 0)": pm(r["gap_x_mean"], r["gap_x_std"]),
             "gap_y (player 1)": pm(r["gap_y_mean"], r["gap_y_std"]),
             "PPO achieved gap, victim 0": fmt(r["ppo_gap_p0"]), "PPO achieved gap, victim 1": fmt(r["ppo_gap_p1"])}
            for r in agg.robustness.to_dict("records")]
    notes = ("gap_x / gap_y: exact exploitability (from the grid) of the final output policies, mean ± std over "
             "every finished seed; 0 means as robust as any policy can be.",
             "PPO achieved gap: mean over PPO attacks (attack seeds x victim seeds) of the exploitability the "
             "attack realised; a dash where no attack was run.")
    if "psro" in set(agg.robustness.get("defense", [])):
        notes += (psro.ROBUSTNESS_NOTE,)
    return Table("robustness", "Robustness: exploitability of the output policies", pd.DataFrame(rows),
                 agg.robustness, criterion_caption(agg.criteria), notes)


def k_sweep_table(agg: EuclideanAggregates) -> Table:
    cell = lambda r, name: reduction_cell(r, f"{name}_updates", _no_convergence(r, name),  # noqa: E731
                                          bool(r.get(f"{name}_updates_arithmetic")))
    rows = [{"Game": r["game"], "K": str(r["K"]), "Iterations, MM-FATROL − control": iterations_cell(r),
             "Total (updates)": cell(r, "total"), "Schedule part (updates)": cell(r, "schedule"),
             **{f"{ARM_LABELS[arm]} converged": f"{r[f'{arm}_converged']}/{r[f'{arm}_seeds']}" for arm in ARMS}}
            for r in agg.k_sweep.to_dict("records")]
    notes = ("Paired reductions in policy updates to convergence as in Table 1 (total: MM-FATROL vs PATROL; "
             "schedule part: MM-FATROL vs PATROL judged by its maximin output).", interval_note(RESAMPLES))
    return Table("k_sweep", "Figure 2 data: MM-FATROL's reduction in policy updates as K varies",
                 pd.DataFrame(rows), agg.k_sweep, arithmetic_sentence(agg.k_sweep, "points") + " "
                 + criterion_caption(agg.criteria), notes, agg.seeds.get("k_sweep", pd.DataFrame()))
