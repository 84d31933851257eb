"""The MuJoCo render step: Figure 1 (one per game, with the published adversaries' panel drawn by
``bench.report.mujoco.published_render``), its one-line reading, and the family's ``Page`` of tables
(``bench.report.mujoco.views``) and figures.

Formats and draws ``bench.report.mujoco.aggregate``'s aggregates; computes no statistic beyond the range a
reading states. Figures use the helpers of ``bench.report.files``.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from bench.report.basics import defense_key, game_key
from bench.report.files import new_figure, save_figure
from bench.report.fmt import value_range
from bench.report.mujoco.aggregate import MujocoAggregates
from bench.report.mujoco.literature_render import FIGURE_TITLE as LITERATURE_TITLE
from bench.report.mujoco.literature_render import STEM as LITERATURE_STEM
from bench.report.mujoco.literature_render import literature_figures, verdict
from bench.report.mujoco.preregistered import REGISTERED_SEEDS
from bench.report.mujoco.published_render import draw_panel, has_draws, label, panels
from bench.report.mujoco.stats_render import (AGGREGATES_STEM, AGGREGATES_TITLE, COMPARISONS_STEM,
                                              HYPOTHESES_STEM, aggregates_figure)
from bench.report.mujoco.views import mujoco_tables
from bench.report.page import Page

LEARNT_POINTS = 0.05
"""An attack whose final rate rises less than this above its step-0 rate is read as not having learnt."""


# -- Figure 1 ----------------------------------------------------------------------------------------------
def figure1(curves: pd.DataFrame, baselines: pd.DataFrame, game: str, transfer: pd.DataFrame | None = None
            ) -> Figure:
    """One subplot per victim seat x attack (objective) of ``game``: the attacker's win rate over attack steps
    per defense (mean line, min-max band over victim seeds x attack seeds, n in the legend), and the original
    opponent's win rate against the same victims dotted in the defense's colour; then, where ``transfer`` has
    rows of the game, a "published adversaries" panel per victim seat (``published_render.draw_panel``)."""
    sub = curves[curves["game"] == game] if "game" in curves else pd.DataFrame()
    cells = sorted({(int(s), str(a), str(o)) for s, a, o in zip(sub["victim_seat"], sub["attack"], sub["objective"])}
                   ) if len(sub) else []
    seats = panels(transfer if transfer is not None else pd.DataFrame(), game)
    fig, axes = new_figure(len(cells) + len(seats), cols=2, size=(6.4, 4.4))
    for ax, seat in zip(axes[len(cells):], seats):
        draw_panel(ax, transfer, game, seat)
    for ax, (seat, attack, objective) in zip(axes, cells):
        part = sub[(sub["victim_seat"] == seat) & (sub["attack"] == attack) & (sub["objective"] == objective)]
        for defense in sorted(set(part["defense"]), key=defense_key):
            line = part[part["defense"] == defense].sort_values("step")
            n = int(line["units"].max())
            drawn, = ax.plot(line["step"], line["mean"].astype(float), label=f"{label(defense)} (n = {n})")
            ax.fill_between(line["step"].astype(float), line["min"].astype(float), line["max"].astype(float),
                            color=drawn.get_color(), alpha=0.2)
            base = baselines[(baselines["game"] == game) & (baselines["victim_seat"] == seat)
                             & (baselines["defense"] == defense)]
            if len(base):
                b = base.iloc[0]
                ax.axhline(float(b["mean"]), color=drawn.get_color(), linestyle=":", linewidth=1.4,
                           label=f"{label(defense)}: original opponent (n = {int(b['victims'])})")
        ax.set_ylim(-0.02, 1.02)
        ax.set(title=f"{game}, victim player_{seat}, {attack} ({objective})", xlabel="attack steps",
               ylabel="attacker win rate")
        ax.legend(fontsize="x-small")
    fig.suptitle("\n".join(title_lines(game, bool(cells), bool(seats) and has_draws(transfer), bool(seats))),
                 fontsize="medium")
    return fig


def title_lines(game: str, attacks: bool, draws: bool, published: bool) -> list[str]:
    """The title says what the figure holds, one short line per key, so a one-panel figure (published
    adversaries only, no attacks yet) neither describes absent curves nor runs past its width."""
    lines = [f"Figure 1, {game}: " + ("attacks on each defense's victims" if attacks else
                                      "published adversaries against each defense's victims")]
    if attacks:
        lines += ["mean, min-max over victim seeds x attack seeds;", "dotted: the victims' original opponent"]
    if published:
        lines += ["published adversaries: a point per victim seed, exact 95% intervals;",
                  "grey x: the original opponent" + ("; hollow: non-loss (wins + ties)" if draws else "")]
    return lines


def mujoco_figures(agg: MujocoAggregates, folder: Path) -> dict[str, list[Path]]:
    """``figure1_<game>`` for every MuJoCo game with attack curves or published adversaries' transfer rows,
    ``aggregates_mujoco`` (IQM and probability of improvement) where transfer rows exist, and
    ``literature_defenses`` where published adversaries played literature victims."""
    out: dict[str, list[Path]] = {}
    games = set(agg.figure1["game"]) if not agg.figure1.empty else set()
    games |= set(agg.transfer["game"]) if not agg.transfer.empty else set()
    for game in sorted(games, key=game_key):
        stem = f"figure1_{game}"
        out[stem] = save_figure(figure1(agg.figure1, agg.baselines, game, agg.transfer), folder, stem)
    if not agg.aggregates.empty:
        out[AGGREGATES_STEM] = save_figure(aggregates_figure(agg.aggregates, agg.improvement), folder,
                                           AGGREGATES_STEM)
    return out | literature_figures(agg.literature, folder)


def figure_titles(figures: dict[str, list[Path]]) -> dict[str, str]:
    titles = {stem: f"Figure 1: attacker win rate over attack steps, {stem.removeprefix('figure1_')}"
              for stem in figures if stem.startswith("figure1_")}
    titles |= {AGGREGATES_STEM: AGGREGATES_TITLE} if AGGREGATES_STEM in figures else {}
    return titles | ({LITERATURE_STEM: LITERATURE_TITLE} if LITERATURE_STEM in figures else {})


def figure1_reading(agg: MujocoAggregates, game: str) -> str:
    """Attackers against the original opponent and against their own untrained start."""
    rob = agg.robustness
    rob = rob[rob["game"] == game] if len(rob) else rob
    if rob.empty:
        return ""
    final, start, base = rob["attacker_win_mean"], rob["step0_mean"], rob["baseline_mean"]
    gain = (final - start).max()
    below = bool((final < base).all())
    verdict = ("attackers stay below the original opponent" if below
               else "some attackers reach the original opponent's rate")
    learnt = (f"and end within {gain * 100:.1f} points of their untrained start: the attacks did not learn"
              if gain < LEARNT_POINTS else f"and rise up to {gain * 100:.1f} points above their start")
    return (f"Final attacker win rates {value_range(final)} against {value_range(base)} for the victims' original opponents "
            f"and {value_range(start)} at step 0: {verdict}, {learnt}.")


def comparison_verdicts(comparisons: pd.DataFrame) -> tuple[str, ...]:
    """How many defense pairs each state holds (tested, separated, not tested), so the index says at once
    whether any comparison found a difference, and how many could not be tested."""
    if comparisons.empty:
        return ()
    counts = comparisons["state"].value_counts()
    parts = ", ".join(f"{n} {state}" for state, n in counts.items())
    return (f"{len(comparisons)} defense pairs compared ({parts}); Holm-corrected within each game, seat and "
            "adversary.",)


def hypothesis_verdicts(hypotheses: pd.DataFrame) -> tuple[str, ...]:
    """One line per pre-registered hypothesis: its verdict, estimate and seeds; below the registered seeds the
    line says it is not yet the registered test (the first seeds are the ones that suggested H1)."""
    return tuple(f"{r['hypothesis']} ({r['action_mode']} actions, {r['seeds']} seeds): {r['verdict']}, "
                 + (f"estimate {100 * r['estimate']:+.1f} points" if r["estimate"] == r["estimate"] else "no estimate")
                 + ("." if r["seeds"] >= REGISTERED_SEEDS
                    else f"; not yet the registered test ({REGISTERED_SEEDS} seeds).")
                 for r in hypotheses.to_dict("records"))


def render(agg: MujocoAggregates, folder: Path) -> Page:
    """Draw the MuJoCo figures into ``folder``; the page of the family's tables (those with data) and figures."""
    tables = tuple(t for t in mujoco_tables(agg) if not t.view.empty)
    figures = mujoco_figures(agg, folder)
    readings = {s: figure1_reading(agg, s.removeprefix("figure1_")) for s in figures if s.startswith("figure1_")}
    readings |= {LITERATURE_STEM: verdict(agg.literature)} if LITERATURE_STEM in figures else {}
    verdicts = {COMPARISONS_STEM: comparison_verdicts(agg.comparisons),
                HYPOTHESES_STEM: hypothesis_verdicts(agg.hypotheses),
                LITERATURE_STEM: (verdict(agg.literature),) if not agg.literature.empty else ()}
    return Page("mujoco", tables, figures, figure_titles(figures), {s: r for s, r in readings.items() if r},
                videos=agg.videos, lead_figure=AGGREGATES_STEM if AGGREGATES_STEM in figures else "",
                verdicts={k: v for k, v in verdicts.items() if any(v)})
