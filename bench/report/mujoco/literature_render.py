"""Rendering of the literature defenses (``bench.report.mujoco.literature``'s rows): the table
``literature_defenses`` and its Figure 1 panel (one subplot per game), and the one line that says what they
show. Formats and draws the loaded rows; computes no statistic beyond counting the signs of the paired
intervals. Figures use ``bench.report.files``' helpers and the markers and colours of Figure 1's "published
adversaries" panel (``published_render``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.axes import Axes

from bench.report.basics import game_key
from bench.report.files import new_figure, save_figure
from bench.report.fmt import DASH, Table
from bench.report.mujoco.literature import ADVERSARY, GROUP, PATROL, RETRAINED, ZOO, cell_command, cell_folder
from bench.report.mujoco.published_render import label, short
from bench.report.paired import RESAMPLES

STEM = "literature_defenses"
TITLE = "Literature defenses: adversaries against the literature's defended victims, zoo victim first"
FIGURE_TITLE = "Figure 1: literature defenses, the adversary's win rate against each victim"


def victim_label(rec: dict[str, Any]) -> str:
    """``Zoo agent (reference)``, ``PATROL minimax``, ``retrained vs guo2021, seed 0``, or the pooled row's."""
    if rec["source"] == ZOO:
        return label(ZOO)
    if rec["source"] == PATROL:
        return f"PATROL {rec['method']}"
    if rec["source"] == RETRAINED and rec["victim_seed"] != "pooled":
        return f"retrained vs {rec['method']}, seed {rec['victim_seed']}"
    return str(rec["victim"])


def opponent_label(rec: dict[str, Any]) -> str:
    """A published adversary by its source (``guo2021``), an ordinary opponent by its spec."""
    return short(rec["opponent"]) if rec["opponent_kind"] == ADVERSARY else f"{rec['opponent']} (ordinary opponent)"


def _points(value: float) -> str:
    return DASH if math.isnan(value) else f"{value:+.1f}"


def rate_text(rec: dict[str, Any]) -> str:
    """``29.8 [25.8, 34.0]`` (percent); the point alone where no interval exists."""
    rate, lo, hi = (100 * float(rec[k]) for k in ("adversary_rate", "adversary_low", "adversary_high"))
    return f"{rate:.1f}" + ("" if math.isnan(lo) else f" [{lo:.1f}, {hi:.1f}]")


def diff_text(rec: dict[str, Any], has_zoo: bool) -> str:
    """The paired difference with its interval; ``reference`` on the zoo row; why there is none otherwise."""
    if rec["source"] == ZOO:
        return "reference"
    if not has_zoo:
        return "no zoo-victim cell on these seeds"
    value = float(rec["diff_points"])
    if math.isnan(value):
        return "no episode outcomes recorded"
    return f"{_points(value)} [{_points(float(rec['diff_low']))}, {_points(float(rec['diff_high']))}]"


def commands(data: pd.DataFrame) -> str:
    """The commands that wrote the cells, with their play options, from the rows themselves."""
    cells = data[data["path"] != ""]
    keys = sorted({(cell_folder(p), e, s, m) for p, e, s, m in
                   zip(cells["path"], cells["episodes"], cells["seed"], cells["action_mode"])})
    return "; ".join(f"`{cell_command(f, e, s, m)}` ({f}/)" for f, e, s, m in keys)


def literature_tables(data: pd.DataFrame) -> list[Table]:
    """The literature defenses table (none without cells): per game and opponent, the zoo victim first."""
    if data.empty:
        return []
    zoo_groups = {tuple(k) for k in data.loc[data["source"] == ZOO, GROUP].itertuples(index=False)}
    lines = []
    for rec in data.to_dict("records"):
        has_zoo = tuple(rec[k] for k in GROUP) in zoo_groups
        lines.append({"Game": rec["game"], "Adversary": opponent_label(rec), "Victim": victim_label(rec),
                      "Victim spec": rec["victim"] if rec["path"] else DASH, "Actions": rec["action_mode"],
                      "Episodes": f"{rec['episodes']:,}" + (f" x {rec['cells']}" if rec["cells"] > 1 else ""),
                      "Adversary wins % [95% CI]": rate_text(rec), "Ties %": f"{100 * rec['tie_rate']:.1f}",
                      "Zoo minus victim, points [95% CI]": diff_text(rec, has_zoo)})
    caption = (f"The rows are the cells of {commands(data)}, read from their files. Per game and opponent (its "
               "cells share their episode seeds), the zoo victim first as the reference, then PATROL's minimax and "
               "self-play victims, then the retrained victims by source and seed and their seeds pooled. PATROL "
               "released one policy per method, so a PATROL row against another is a comparison of two policies, "
               "not of two methods.")
    notes = ("Adversary wins: the opponent's win rate against the victim, with its exact Clopper-Pearson 95% "
             "interval over episodes (bench.core.outcomes.rate_interval); the opponent is a published adversary "
             "(the positive control: each retrained victim against the adversary it was retrained against) or, "
             "marked, an ordinary opponent (cross-play: the zoo opponent, PATROL's co-trained parties).",
             "Zoo minus victim: the zoo victim's adversary win rate minus this victim's on the same episode seeds, "
             f"in points (positive: the victim is harder to beat), with a 95% percentile bootstrap interval over "
             f"episode pairs ({RESAMPLES} resamples, seeded; bench.report.paired.paired_difference). Pooled rows: "
             "each episode's mean outcome over the seeds, its mean with a 95% percentile bootstrap interval over "
             "episodes (bench.report.paired.mean_interval) and its difference from the zoo victim paired by "
             "episode; Episodes: per cell x cells. A row whose opponent never played the zoo victim on its seeds "
             "says so and has no difference. The CSV adds the discordant episodes and McNemar's exact p for each single victim.")
    return [Table(STEM, TITLE, pd.DataFrame(lines), data.reset_index(drop=True), caption, notes)]


def verdict(data: pd.DataFrame) -> str:
    """How many victims the adversary beats less often than the zoo victim on the same seeds, how many more
    often, how many within their interval of it, and the range of the differences (single victims, not pools)."""
    single = data[(data["source"] != ZOO) & (data["victim_seed"] != "pooled")].dropna(subset=["diff_points"])
    if single.empty:
        return ""
    above, below = int((single["diff_low"] > 0).sum()), int((single["diff_high"] < 0).sum())
    return (f"Of {len(single)} literature victims paired with the zoo victim against the same adversary on the "
            f"same episode seeds, {above} are beaten less often (paired 95% interval above 0), {below} more often "
            f"(below 0) and {len(single) - above - below} within their interval of it; differences "
            f"{single['diff_points'].min():+.1f} to {single['diff_points'].max():+.1f} points.")


def _tick(rec: dict[str, Any]) -> str:
    if rec["source"] == ZOO:
        return "zoo"
    if rec["source"] == PATROL:
        return f"PATROL {rec['method']}"
    if rec["source"] == RETRAINED:
        return f"{rec['method']} {'pooled' if rec['victim_seed'] == 'pooled' else 's' + str(rec['victim_seed'])}"
    return str(rec["victim"])


def draw_game(ax: Axes, rows: pd.DataFrame, game: str) -> None:
    """One game's panel: per adversary group (same opponent, mode, episodes, seed) a point per victim with its
    interval, the zoo victim as a grey cross and a dashed line across the group in the group's colour."""
    ticks: list[str] = []
    for j, (key, group) in enumerate(rows.groupby(GROUP, sort=False)):
        color = f"C{j % 10}"
        xs = list(range(len(ticks), len(ticks) + len(group)))
        recs = group.to_dict("records")
        for x, rec in zip(xs, recs):
            rate = float(rec["adversary_rate"])
            lo, hi = float(rec["adversary_low"]), float(rec["adversary_high"])
            err = [[rate - lo], [hi - rate]] if not math.isnan(lo) else None
            zoo = rec["source"] == ZOO
            ax.errorbar([x], [rate], yerr=err, fmt="x" if zoo else ("D" if rec["victim_seed"] == "pooled" else "o"),
                        markersize=4, capsize=1.5, linewidth=0.8, color="0.45" if zoo else color)
            if zoo:
                ax.hlines(rate, xs[0] - 0.4, xs[-1] + 0.4, colors=color, linestyles="dashed", linewidth=1.0)
        ax.plot([], [], "o", color=color, label=f"{short(key[1])} ({key[2]}, {key[3]:,} episodes)")
        ticks += [_tick(r) for r in recs]
    ax.set_xticks(range(len(ticks)), ticks, rotation=60, ha="right", fontsize="x-small")
    ax.set_ylim(-0.02, 1.02)
    ax.set(title=game, ylabel="adversary win rate")
    ax.legend(fontsize="x-small", loc="upper right")


def literature_figures(data: pd.DataFrame, folder: Path) -> dict[str, list[Path]]:
    """``literature_defenses`` where any published adversary played a literature victim: one panel per game."""
    adv = data[data["opponent_kind"] == ADVERSARY] if not data.empty else data
    if adv.empty:
        return {}
    games = sorted(set(adv["game"]), key=game_key)
    fig, axes = new_figure(len(games), cols=2, size=(6.4, 4.4))
    for ax, game in zip(axes, games):
        draw_game(ax, adv[adv["game"] == game], game)
    fig.suptitle("Figure 1, literature defenses: published adversaries against the literature's victims\n"
                 "exact 95% intervals (pooled seeds: bootstrap over episodes); grey x and dashed: the zoo victim "
                 "(reference)", fontsize="medium")
    return {STEM: save_figure(fig, folder, STEM)}
