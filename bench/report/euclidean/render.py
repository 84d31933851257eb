"""The Euclidean render step: Figure 2 (the K sweep), the convergence and attack figures, and the family's
``Page`` of tables (``bench.report.euclidean.views``), figures and readings.

It formats and draws, it never computes a statistic. Figures use matplotlib's object API on an Agg canvas (no
pyplot, so no global backend state) through ``bench.report.files``, and every file is written atomically.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from bench.report.basics import defense_key, game_key
from bench.report.euclidean import psro
from bench.report.euclidean.aggregate import EuclideanAggregates
from bench.report.euclidean.readings import readings
from bench.report.euclidean.views import (arithmetic_sentence, criterion_caption, k_sweep_table, robustness_table,
                                          table1_costs, table1_reductions)
from bench.report.files import new_figure, save_figure
from bench.report.fmt import Table, label
from bench.report.page import Page
from bench.report.paired import MIN_PAIRS, split_values


def figure2(sweep: pd.DataFrame) -> Figure:
    """Figure 2: per game, MM-FATROL's total reduction in policy updates (solid, measured) and its schedule part
    (dashed) against K. A schedule-part point where both arms converged on the same iteration in every pair is
    the schedule's arithmetic (hollow marker, no band); a band only where an interval exists (from MIN_PAIRS
    pairs), else the per-seed values as dots; "no convergence" points are left out."""
    fig, (ax,) = new_figure(1, size=(6.5, 4.2))
    for game in sorted(set(sweep["game"]), key=game_key):
        sub = sweep[sweep["game"] == game].sort_values("K")
        color = None
        for name, style in (("total", "-"), ("schedule", "--")):
            prefix = f"{name}_updates"
            part = sub[~sub[f"{name}_no_convergence"].astype(bool) & sub[prefix].notna()]
            if part.empty:
                continue
            arith = part[f"{prefix}_arithmetic"].astype(bool).to_numpy()
            what = "total (measured)" if name == "total" else "schedule part"
            line, = ax.plot(part["K"], part[prefix] * 100, linestyle=style, color=color, label=f"{game}, {what}")
            color = line.get_color()
            ax.plot(part["K"][~arith], part[prefix][~arith] * 100, "o", color=color)
            ax.plot(part["K"][arith], part[prefix][arith] * 100, "o", mfc="white", color=color)
            banded = part[part[f"{prefix}_lo"].notna()]
            ax.fill_between(banded["K"], banded[f"{prefix}_lo"] * 100, banded[f"{prefix}_hi"] * 100, color=color,
                            alpha=0.12)
            for k, text, exact in zip(part["K"], part[f"{prefix}_per_seed"], arith):
                values = split_values(text)
                if not exact and len(values) < MIN_PAIRS:
                    ax.plot([k] * len(values), np.asarray(values) * 100, ".", color=color, alpha=0.5)
    ax.axhline(0, color="grey", linewidth=0.8)
    ax.set(title="MM-FATROL's reduction in policy updates vs PATROL\n(dashed: the schedule's part, vs the maximin "
           "control; hollow: schedule arithmetic\nat the convergence iteration; dots: per seed below "
           f"{MIN_PAIRS} pairs)", xlabel="pool size K", ylabel="reduction in policy updates (%)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="x-small", ncol=2)
    else:
        ax.text(0.5, 0.5, "no K where both arms converged", ha="center", va="center", transform=ax.transAxes)
    return fig


def _band_plot(ax: Axes, sub: pd.DataFrame, x: str, name: str, color: str | None = None) -> str:
    """A mean line and its min-max band; returns the colour used."""
    sub = sub.sort_values(x)
    line, = ax.plot(sub[x], sub["mean"].astype(float), label=name, color=color)
    ax.fill_between(sub[x].astype(float), sub["min"].astype(float), sub["max"].astype(float),
                    color=line.get_color(), alpha=0.2)
    return line.get_color()


def convergence_figure(conv: pd.DataFrame, criteria: list[tuple[float, int]]) -> Figure:
    """One subplot per game: distance to the reference point per defense (mean, min-max over seeds)."""
    game_list = sorted(set(conv["game"]), key=game_key)
    fig, axes = new_figure(len(game_list))
    for ax, game in zip(axes, game_list):
        sub = conv[conv["game"] == game]
        for defense in sorted(set(sub["defense"]), key=defense_key):
            _band_plot(ax, sub[sub["defense"] == defense], "iteration", label(defense))
        for tol in sorted({t for t, _ in criteria}):
            ax.axhline(tol, color="grey", linestyle="--", linewidth=0.8, label=f"tolerance {tol:g}")
        if (sub["min"].astype(float) > 0).all():
            ax.set_yscale("log")
        ax.set(title=game, xlabel="iteration", ylabel="distance (fraction of half-width)")
        ax.legend(fontsize="small")
    fig.suptitle("Convergence: selected pair's distance to the reference point (mean, min-max over seeds)")
    return fig


def attack_figure(curves: pd.DataFrame) -> Figure:
    """One subplot per game x victim seat: the learned attacks' achieved gap over attack steps per defense
    (mean line, min-max band), with each defense's exact exploitability (the best response) dotted, as the
    ceiling a learned attack can reach. Symlog y: early attackers are far below zero."""
    cells = sorted({(g, int(p)) for g, p in zip(curves["game"], curves["victim_player"])}, key=lambda c: (game_key(c[0]), c[1]))
    fig, axes = new_figure(len(cells), cols=2)
    for ax, (game, player) in zip(axes, cells):
        sub = curves[(curves["game"] == game) & (curves["victim_player"].astype(int) == player)]
        learned, exact = sub[sub["attack"] != "best_response"], sub[sub["attack"] == "best_response"]
        for defense in sorted(set(sub["defense"]), key=defense_key):
            color = None
            for attack, part in learned[learned["defense"] == defense].groupby("attack"):
                color = _band_plot(ax, part, "step", f"{label(defense)} ({attack})", color)
            ceiling = exact[exact["defense"] == defense]["mean"].astype(float)
            if len(ceiling):
                ax.axhline(float(ceiling.mean()), color=color, linestyle=":", linewidth=1.2)
        values = sub["mean"].astype(float).abs()
        ax.set_yscale("symlog", linthresh=max(float(values.max()) * 1e-3, 1e-6))
        ax.set(title=f"{game}, victim player {player}", xlabel="attack step", ylabel="achieved gap")
        ax.legend(fontsize="x-small")
    fig.suptitle("Learned attacks vs each defense's victims\n(mean, min-max over seeds; dotted: exact best response)")
    return fig


# -- the page --------------------------------------------------------------------------------
def write_figures(agg: EuclideanAggregates, folder: Path) -> dict[str, list[Path]]:
    """Every figure the data allows (attack curves only where attacks recorded curves)."""
    out: dict[str, list[Path]] = {}
    if not agg.k_sweep.empty:
        out["figure2_k_sweep"] = save_figure(figure2(agg.k_sweep), folder, "figure2_k_sweep")
    if not agg.convergence.empty:
        out["convergence"] = save_figure(convergence_figure(agg.convergence, agg.criteria), folder, "convergence")
    if not agg.attack_curves.empty:
        out["attack_curves"] = save_figure(attack_figure(agg.attack_curves), folder, "attack_curves")
    return out


FIGURE_TITLES = {"figure2_k_sweep": "Figure 2: reduction in policy updates as K varies",
                 "convergence": "Convergence of each defense", "attack_curves": "Attack curves"}


def psro_table(frame: pd.DataFrame) -> Table:
    """The games 6-7 table, from ``bench.report.euclidean.psro``'s own view."""
    view, caption, notes = psro.view(frame)
    return Table("psro_games67", psro.TITLE, view, frame, caption, notes)


def render(agg: EuclideanAggregates, folder: Path) -> Page:
    """Draw the Euclidean figures into ``folder``; the page of the family's tables (those with data), figures,
    readings, and the convergence criterion for the report's head."""
    tables = [table1_costs(agg), table1_reductions(agg), robustness_table(agg), k_sweep_table(agg)]
    if not agg.psro.empty:
        tables.append(psro_table(agg.psro))
    figures = write_figures(agg, folder)
    finding = arithmetic_sentence(agg.table1)
    return Page("euclidean", tuple(t for t in tables if not t.view.empty), figures,
                {s: t for s, t in FIGURE_TITLES.items() if s in figures}, readings(agg, list(figures)),
                lead=criterion_caption(agg.criteria),
                verdicts={"table1_reductions": (finding,)} if finding else {})
