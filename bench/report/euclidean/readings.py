"""One-line readings of the Euclidean figures, computed from the same aggregates the figures draw (never
hard-coded; the MuJoCo Figure 1's is ``bench.report.mujoco.render.figure1_reading``).

A figure in the HTML report comes with the sentence a careful reader would say on seeing it ("attackers stay
below the original opponent: the attacks did not learn"). Each reading below is a pure function of the
numbers: it states the range it read and which way the comparison came out, so a different result gives a
different sentence.
"""
from __future__ import annotations

from bench.report.euclidean.aggregate import EuclideanAggregates
from bench.report.fmt import value_range


def figure2_reading(agg: EuclideanAggregates) -> str:
    sweep = agg.k_sweep
    if sweep.empty:
        return ""
    shown = sweep[~sweep["schedule_no_convergence"].astype(bool)]
    arith = int(shown["schedule_updates_arithmetic"].astype(bool).sum())
    total = shown["total_updates"].dropna()
    span = f"the total reduction spans {value_range(total)}; " if len(total) else ""
    text = (f"{span}the schedule part is the schedule's arithmetic at the convergence iteration on {arith} of "
            f"{len(shown)} (game, K) points" + (", so its rise with K there is counting, not a measured speed-up."
                                                if arith else ": it is measured everywhere."))
    return text[0].upper() + text[1:]


def convergence_reading(agg: EuclideanAggregates) -> str:
    t1 = agg.table1
    if t1.empty:
        return ""
    parts = [f"{arm} {int(t1[f'{arm}_converged'].sum())}/{int(t1[f'{arm}_seeds'].sum())}"
             for arm in ("patrol", "mmfatrol")]
    never = [str(g) for g, c in zip(t1["game"], t1["mmfatrol_converged"]) if int(c) == 0]
    tail = f"; MM-FATROL never converged on {', '.join(never)}" if never else ""
    return f"Runs whose selected pair converged, over the Table 1 games: {', '.join(parts)}{tail}."


def attack_reading(agg: EuclideanAggregates) -> str:
    curves = agg.attack_curves
    learned = curves[curves["attack"] != "best_response"] if len(curves) else curves
    if learned.empty:
        return ""
    last = learned.sort_values("step").groupby(["game", "defense", "attack", "victim_player"]).tail(1)
    return (f"Learned attacks end at a mean achieved gap of {value_range(last['mean'], lambda v: f'{v:.3g}')} "
            "(the dotted lines are the exact best response, the most an attack can reach).")


def readings(agg: EuclideanAggregates, stems: list[str]) -> dict[str, str]:
    """The reading of every figure stem that has one (empty readings are left out)."""
    out = {"figure2_k_sweep": figure2_reading(agg) if "figure2_k_sweep" in stems else "",
           "convergence": convergence_reading(agg) if "convergence" in stems else "",
           "attack_curves": attack_reading(agg) if "attack_curves" in stems else ""}
    return {k: v for k, v in out.items() if v}
