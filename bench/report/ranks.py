"""Ranks that count only separations, shared by the MuJoCo aggregation
(``bench.report.mujoco.aggregate``), the published adversaries' measure (``bench.report.mujoco.published``)
and the transfer table (``bench.report.mujoco.transfer``), so that each imports them from below and none
imports another.

A defense's rank is 1 + the number of defenses whose attacker win rate a t-test over victim seeds, Holm-corrected
within the group (``bench.report.separation``), puts below its own; reference victims (zoo agents, policy
files) are shown beside the defenses, never ranked.
"""
from __future__ import annotations

import pandas as pd

from bench.core.outcomes import rate_interval
from bench.report.basics import defense_key, game_key
from bench.report.separation import (IDENTICAL, NOT_SEPARATED, NOT_TESTED, SEPARATED, compare, family,
                                     family_name, side)

REFERENCES = ("zoo", "file")
"""Victims that are no defense's output (zoo agents, policy files): shown beside the defenses, never ranked."""


GROUP = ["game", "victim_seat", "attack", "objective"]
COMPARISON_COLUMNS = [*GROUP, "a", "b", "n_a", "n_b", "test", "diff", "lo", "hi", "p", "p_holm", "mdd", "state",
                      "note", "family"]


def group_name(key: tuple) -> str:
    """``<kick_and_defend, player_0, adv:gleave2020:kick_and_defend (published)>``: one family's group."""
    game, seat, attack, objective = key
    return f"<{game}, player_{int(seat)}, {attack} ({objective})>"


def comparisons(frame: pd.DataFrame, units: pd.DataFrame) -> pd.DataFrame:
    """Every pair of ranked defenses per group of ``frame`` (``GROUP`` keys), tested over victim seeds on
    ``units`` (one row per attack run or transfer file: ``attacker_win``, ``episodes``, ``victim_seed``,
    ``victim_digest``) and Holm-corrected within the group (``bench.report.separation``)."""
    rows = []
    for key, sub in frame.groupby(GROUP, sort=False):
        mine = units[(units[GROUP] == pd.Series(key, index=GROUP)).all(axis=1)]
        names = sorted(set(sub["defense"]) - set(REFERENCES), key=defense_key)
        sides = {d: side(d, mine[mine["defense"] == d]) for d in names}
        tests = family([compare(sides[a], sides[b]) for i, a in enumerate(names) for b in names[i + 1:]])
        name = family_name(sum(c.tested for c in tests), group_name(key))
        rows += [{**dict(zip(GROUP, key)), **{f: getattr(c, f) for f in COMPARISON_COLUMNS[4:-1]}, "family": name}
                 for c in tests]
    return pd.DataFrame(rows, columns=COMPARISON_COLUMNS)


def _verdicts(tests: pd.DataFrame, names: list[str]) -> tuple[dict[str, list[str]], dict[str, list[str]]]:
    """Per defense, the defenses separated below it and above it."""
    below: dict[str, list[str]] = {d: [] for d in names}
    above: dict[str, list[str]] = {d: [] for d in names}
    for c in tests[tests["state"] == SEPARATED].to_dict("records"):
        high, low = (c["a"], c["b"]) if c["diff"] > 0 else (c["b"], c["a"])  # low: the lower attacker win rate
        below[high].append(low)
        above[low].append(high)
    return below, above


def group_state(tests: pd.DataFrame) -> str:
    """A group's reading: ``separated`` where any pair is, ``not separated`` where pairs were tested and none
    is, else why nothing was tested (all identical victims, or too few seeds)."""
    if (tests["state"] == SEPARATED).any():
        return SEPARATED
    if (tests["state"] == NOT_SEPARATED).any():
        return NOT_SEPARATED
    return IDENTICAL if len(tests) and (tests["state"] == IDENTICAL).all() else NOT_TESTED


def rank(frame: pd.DataFrame, units: pd.DataFrame) -> pd.DataFrame:
    """Per game, seat, attack and objective: ``rank`` = 1 + the defenses separated below this one,
    ``below`` / ``above`` the defenses separated from it on either side, and ``group_state`` the group's
    reading (``group_state``). Reference victims (REFERENCES) get rank 0, last."""
    tested = comparisons(frame, units)
    parts = []
    for key, sub in frame.groupby(GROUP, sort=False):
        tests = tested[(tested[GROUP] == pd.Series(key, index=GROUP)).all(axis=1)]
        ranked = sub[~sub["defense"].isin(REFERENCES)].copy()
        below, above = _verdicts(tests, list(ranked["defense"]))
        ranked["rank"] = [1 + len(below[d]) for d in ranked["defense"]]
        ranked["below"] = [", ".join(sorted(below[d], key=defense_key)) for d in ranked["defense"]]
        ranked["above"] = [", ".join(sorted(above[d], key=defense_key)) for d in ranked["defense"]]
        ranked["group_state"] = group_state(tests)
        ranked = ranked.assign(_d=ranked["defense"].map(defense_key)).sort_values(
            ["rank", "attacker_win_mean", "_d"]).drop(columns="_d")
        refs = sub[sub["defense"].isin(REFERENCES)].assign(rank=0, below="", above="", group_state="")
        parts.append(pd.concat([ranked, refs]))
    out = pd.concat(parts, ignore_index=True)
    order = out["game"].map(game_key).tolist()
    return out.assign(_g=order, _r=out["rank"].replace(0, len(out) + 1)).sort_values(
        ["_g", "victim_seat", "attack", "objective", "_r"], kind="stable").drop(columns=["_g", "_r"]).reset_index(drop=True)
