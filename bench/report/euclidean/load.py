"""The Euclidean load step: the family's runs (``bench.report.runs``) and their attacks, as tidy frames.

A Euclidean attack lives beside its victim (``runs/<id>/attacks/<attack_id>/``): ``summary.json`` (written
last, so a folder without it is an attack in flight, left out) with the exact exploitability the attack
realised, and ``curve.csv`` (its achieved gap over attack steps). Nothing here computes a statistic; a file
that misses a key the report needs is a BenchError naming it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pandas as pd

from bench.core.store import Run, read_csv, read_json
from bench.report.basics import field, number
from bench.report.runs import RUN_KEYS, StoredRuns, concat_or_empty, runs_of

ATTACK_COLUMNS = (*RUN_KEYS, "attack_id", "attack", "victim_player", "attack_seed", "exploitability",
                  "attacker_payoff", "achieved_gap")
CURVE_KEYS = (*RUN_KEYS, "attack_id", "attack", "victim_player", "attack_seed")


@dataclass(frozen=True)
class EuclideanData:
    """The Euclidean parts of the report, as frames; nothing downstream opens a file."""

    runs: pd.DataFrame
    """The finished Euclidean runs (``bench.report.runs``'s rows of this family)."""
    metrics: pd.DataFrame
    """Every run's metric rows (``StoredRuns.metrics``); each aggregate reads those of its runs."""
    attacks: pd.DataFrame
    """One row per attack summary, with the victim run's RUN_KEYS."""
    curves: pd.DataFrame
    """``curve.csv`` rows of every attack, with CURVE_KEYS."""


def attack_rows(run: Run, keys: dict[str, Any]) -> tuple[list[dict[str, Any]], list[pd.DataFrame]]:
    """Summaries and curves of the run's finished attacks (a folder without ``summary.json`` is in flight)."""
    folder = run.path / "attacks"
    summaries: list[dict[str, Any]] = []
    curves: list[pd.DataFrame] = []
    for sub in sorted(folder.iterdir()) if folder.is_dir() else []:
        spath = sub / "summary.json"
        if not spath.is_file():
            continue
        data = read_json(spath)
        tags = {**keys, "attack_id": sub.name, "attack": str(field(data, "attack", spath)),
                "victim_player": int(number(field(data, "victim_player", spath), spath, "victim_player")),
                "attack_seed": int(number(field(data, "seed", spath), spath, "seed"))}
        summaries.append({**tags, **{k: number(data.get(k), spath, k)
                                     for k in ("exploitability", "attacker_payoff", "achieved_gap")}})
        if (sub / "curve.csv").is_file():
            curve = read_csv(sub / "curve.csv")
            curves.append(curve.assign(**tags)[[*tags, *curve.columns]])
    return summaries, curves


def load(stored: StoredRuns) -> EuclideanData:
    """The Euclidean runs of ``stored`` and the finished attacks on them."""
    attacks: list[dict[str, Any]] = []
    curves: list[pd.DataFrame] = []
    for finished in stored.of("euclidean"):
        run_attacks, run_curves = attack_rows(finished.run, finished.keys)
        attacks.extend(run_attacks)
        curves.extend(run_curves)
    return EuclideanData(runs=runs_of(stored.runs, "euclidean"), metrics=stored.metrics,
                         attacks=pd.DataFrame(attacks, columns=list(ATTACK_COLUMNS)),
                         curves=concat_or_empty(curves, CURVE_KEYS))
