"""The load step of the "literature defenses" table: the cells ``bench literature control`` writes under
``<root>/cells/`` (each retrained victim against the adversary it was retrained against, beside the zoo victim)
and ``bench literature crossplay`` writes under ``<root>/crossplay/`` (literature victims against ordinary
opponents), one JSON file per cell (``bench.adversaries.fidelity.play_specs``'s row plus the cell's keys). A
results root of ``bench reproduce --suite mujoco`` keeps them one level down, ``<root>/literature/cells/``
(``REPRODUCE_FOLDER``), beside its runs; both layouts are read, so a folder of cells alone
(``results/literature_victims/``) and a reproduction's root report the same table.

One row per cell: game, opponent (its spec, and whether it is a published adversary, ``adv:``, or an ordinary
opponent), victim spec, action mode, episodes, seed, the opponent's wins and ties, its win rate with the exact
Clopper-Pearson interval (``bench.core.outcomes.rate_interval``). Cells of the same game, opponent, action
mode, episodes and seed share their episode seeds (common random numbers), so the zoo victim's cell among
them is the reference: every other victim's row carries the paired difference (zoo minus this victim, in
points: positive means the victim is harder to beat), episode by episode, with its percentile-bootstrap
interval over episodes (``bench.report.paired.paired_difference``) and McNemar's exact test. The retrained
victims of one source get a row pooling their seeds (each episode's mean outcome over the seeds), as
``bench.literature.control`` tabulates them: the one function both use is ``compare`` here.

A cell that does not parse, or whose counts disagree with its episodes, is a one-line BenchError naming the
file (as every MuJoCo input of the report): a skipped cell would silently change a reference or a pool.
Reads files only; plays nothing.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.core.outcomes import rate_interval
from bench.report.basics import field as need
from bench.report.basics import game_key, number
from bench.report.paired import mean_interval, paired_difference

REPRODUCE_FOLDER = "literature"
"""The folder of a results root that ``bench reproduce --suite mujoco`` plays its literature cells into
(``bench.literature.phase``), as ``bench literature control --out <root>/literature`` would."""
CELL_KINDS = ("cells", "crossplay")
"""Where ``bench literature control`` and ``bench literature crossplay`` write their cells (under ``--out``)."""
CELL_FOLDERS = (*CELL_KINDS, *(f"{REPRODUCE_FOLDER}/{k}" for k in CELL_KINDS))
"""Every folder of a root whose cells the report reads: a folder of cells alone, and a reproduction's root."""
ZOO, PATROL, RETRAINED = "zoo", "patrol2023", "retrained"
SOURCE_ORDER = (ZOO, PATROL, RETRAINED)
ADVERSARY, OPPONENT = "published adversary", "ordinary opponent"
GROUP = ["game", "opponent", "action_mode", "episodes", "seed"]
"""Cells that share these share their episode seeds: the zoo victim's among them is the reference."""
COLUMNS = ["game", "opponent_kind", "opponent", "source", "method", "victim_seed", "victim", "action_mode", "episodes",
           "seed", "cells", "adversary_wins", "ties", "adversary_rate", "adversary_low", "adversary_high", "tie_rate",
           "diff_points", "diff_low", "diff_high", "discordant", "mcnemar_p", "path"]


def has_cells(root: Path) -> bool:
    """Whether ``root`` holds any literature cell (so the report has this table to build and check)."""
    return any(any((Path(root) / f).glob("*.json")) for f in CELL_FOLDERS)


def episode_wins(record: dict[str, Any]) -> np.ndarray:
    """The opponent's win (1) or not (0) per episode, in episode order, from ``adv_outcomes`` (``w``/``l``/``t``)."""
    return np.array([c == "w" for c in record["adv_outcomes"]], dtype=float)


def compare(zoo: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Zoo minus victim adversary win rate in points, paired by episode (several ``rows``: their mean per
    episode, i.e. the seeds pooled), with its bootstrap interval; for one row also McNemar's exact p."""
    from scipy.stats import binomtest

    a = episode_wins(zoo)
    b = np.mean([episode_wins(r) for r in rows], axis=0)
    diff, lo, hi = paired_difference(a, b)
    out = {"diff_points": 100 * diff, "diff_low": 100 * lo, "diff_high": 100 * hi}
    if len(rows) == 1:
        only_zoo, only_ret = int(((a == 1) & (b == 0)).sum()), int(((a == 0) & (b == 1)).sum())
        n = only_zoo + only_ret
        out.update(discordant=f"{only_zoo}/{only_ret}", mcnemar_p=binomtest(only_zoo, n).pvalue if n else 1.0)
    return out


def victim_parts(spec: str) -> tuple[str, str, str]:
    """(source, method, seed) of a victim spec: ``zoo:<game>:v<n>:<seat>`` -> (zoo, v<n>, ""),
    ``lit:patrol2023:<game>:<method>:<seat>`` -> (patrol2023, method, ""),
    ``lit:retrained:<game>:<adversary>:<seed>:<seat>`` -> (retrained, adversary, seed). The grammar is
    ``bench.literature``'s (``resolve.SPEC_FORM``); the report sits below that layer, so it reads the fields by
    position and leaves any other spec as its own source."""
    parts = spec.split(":")
    if parts[0] == ZOO and len(parts) >= 3:
        return ZOO, parts[2], ""
    if parts[:2] == ["lit", PATROL] and len(parts) >= 4:
        return PATROL, parts[3], ""
    if parts[:2] == ["lit", RETRAINED] and len(parts) >= 5:
        return RETRAINED, parts[3], parts[4]
    return spec, "", ""


def read_cell(path: Path, root: Path) -> dict[str, Any]:
    """One cell file as a record with its keys checked; a bad file is one line naming it."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise BenchError(f"corrupt cell file {path}: {str(err).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise BenchError(f"corrupt cell file {path}: not an object")
    rec = {k: str(need(data, k, path)) for k in ("game", "attacker", "victim", "mode")}
    for key in ("episodes", "seed", "wins", "ties"):
        value = number(need(data, key, path), path, key)
        if math.isnan(value) or value < 0 or value != int(value):
            raise BenchError(f"corrupt cell file {path}: {key!r} is {data[key]!r}")
        rec[key] = int(value)
    if rec["wins"] + rec["ties"] > rec["episodes"] or rec["episodes"] == 0:
        raise BenchError(f"corrupt cell file {path}: {rec['wins']} wins + {rec['ties']} ties of {rec['episodes']} "
                         "episodes")
    outcomes = data.get("adv_outcomes")
    if outcomes is not None and (not isinstance(outcomes, str) or len(outcomes) != rec["episodes"]
                                 or set(outcomes) - set("wlt") or outcomes.count("w") != rec["wins"]
                                 or outcomes.count("t") != rec["ties"]):
        raise BenchError(f"corrupt cell file {path}: 'adv_outcomes' disagrees with its episodes, wins and ties")
    return {**rec, "adv_outcomes": outcomes, "path": path.relative_to(root).as_posix(),
            "git_commit": str(data.get("git_commit", "unknown")), "seconds": number(data.get("seconds"), path, "seconds")}


def read_cells(root: Path) -> list[dict[str, Any]]:
    """Every cell of ``CELL_FOLDERS`` under ``root``, folder by folder in file-name order."""
    root = Path(root)
    return [read_cell(p, root) for f in CELL_FOLDERS for p in sorted((root / f).glob("*.json"))]


def _row(rec: dict[str, Any], zoo: dict[str, Any] | None) -> dict[str, Any]:
    source, method, seed = victim_parts(rec["victim"])
    n = rec["episodes"]
    rate, lo, hi = rate_interval(rec["wins"], n)
    row = {"game": rec["game"], "opponent_kind": ADVERSARY if rec["attacker"].startswith("adv:") else OPPONENT,
           "opponent": rec["attacker"], "source": source, "method": method, "victim_seed": seed,
           "victim": rec["victim"], "action_mode": rec["mode"], "episodes": n, "seed": rec["seed"], "cells": 1,
           "adversary_wins": rec["wins"], "ties": rec["ties"], "adversary_rate": rate, "adversary_low": lo,
           "adversary_high": hi, "tie_rate": rec["ties"] / n, "path": rec["path"]}
    if zoo is not None and zoo is not rec and rec["adv_outcomes"] and zoo["adv_outcomes"]:
        row.update(compare(zoo, [rec]))
    return row


def _pool(recs: list[dict[str, Any]], zoo: dict[str, Any] | None, method: str) -> dict[str, Any]:
    """The seeds of one retrained source pooled: each episode's mean outcome over the seeds, its mean with a
    percentile-bootstrap interval over episodes (the episodes, not the seeds' cells, are the independent units)."""
    first, n = recs[0], recs[0]["episodes"]
    wins, ties = sum(r["wins"] for r in recs), sum(r["ties"] for r in recs)
    paired = all(r["adv_outcomes"] for r in recs)
    rate, lo, hi = (mean_interval(np.mean([episode_wins(r) for r in recs], axis=0)) if paired
                    else (wins / (n * len(recs)), math.nan, math.nan))
    row = {"game": first["game"], "opponent_kind": ADVERSARY if first["attacker"].startswith("adv:") else OPPONENT,
           "opponent": first["attacker"], "source": RETRAINED, "method": method, "victim_seed": "pooled",
           "victim": f"retrained vs {method}, {len(recs)} seeds pooled", "action_mode": first["mode"], "episodes": n,
           "seed": first["seed"], "cells": len(recs), "adversary_wins": wins, "ties": ties, "adversary_rate": rate,
           "adversary_low": lo, "adversary_high": hi, "tie_rate": ties / (n * len(recs)), "path": ""}
    if zoo is not None and paired and zoo["adv_outcomes"]:
        row.update(compare(zoo, recs))
    return row


def _victim_key(rec: dict[str, Any]) -> tuple[Any, ...]:
    source, method, seed = victim_parts(rec["victim"])
    order = SOURCE_ORDER.index(source) if source in SOURCE_ORDER else len(SOURCE_ORDER)
    return order, source, method, int(seed) if seed.isdigit() else -1, seed


def group_rows(recs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One group's rows: the zoo victim first (the reference), then PATROL's victims by method, then the
    retrained victims by source and seed, each source's pool (two seeds or more) after its seeds."""
    recs = sorted(recs, key=_victim_key)
    zoo = next((r for r in recs if victim_parts(r["victim"])[0] == ZOO), None)
    rows: list[dict[str, Any]] = []
    for i, rec in enumerate(recs):
        rows.append(_row(rec, zoo))
        source, method, _ = victim_parts(rec["victim"])
        following = victim_parts(recs[i + 1]["victim"])[:2] if i + 1 < len(recs) else None
        same = [r for r in recs if victim_parts(r["victim"])[:2] == (RETRAINED, method)]
        if source == RETRAINED and following != (RETRAINED, method) and len(same) > 1:
            rows.append(_pool(same, zoo, method))
    return rows


def _group_key(key: tuple[Any, ...]) -> tuple[Any, ...]:
    game, opponent, mode, episodes, seed = key
    return game_key(game), not opponent.startswith("adv:"), opponent, mode, episodes, seed


def load_literature(recs: list[dict[str, Any]]) -> pd.DataFrame:
    """The literature defenses' rows of ``read_cells``' records (empty, with the columns, where there are none)."""
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for rec in recs:
        groups.setdefault((rec["game"], rec["attacker"], rec["mode"], rec["episodes"], rec["seed"]), []).append(rec)
    rows = [row for key in sorted(groups, key=_group_key) for row in group_rows(groups[key])]
    return pd.DataFrame(rows, columns=COLUMNS)


COMMANDS = {"cells": "bench literature control", "crossplay": "bench literature crossplay"}
"""The command that writes each kind of cell folder."""


def cell_folder(path: str) -> str:
    """The folder of a cell's root-relative path (one of ``CELL_FOLDERS``)."""
    return path.rsplit("/", 1)[0]


def cell_command(folder: str, episodes: int, seed: int, mode: str) -> str:
    """The command that plays ``folder``'s cells of these settings again (a rerun skips the cells present); a
    reproduction's folder names its ``--out`` under the results folder (``DIR``, as in ``bench report DIR``)."""
    parent, _, kind = folder.rpartition("/")
    out = f" --out DIR/{parent}" if parent else ""
    return f"{COMMANDS[kind]}{out} --episodes {episodes} --seed {seed} --mode {mode}"


def literature_provenance(recs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A provenance row per cell folder and play settings: the command that plays its cells again (a rerun
    skips the cells present), their commits, their summed seconds."""
    rows = []
    keys = sorted({(cell_folder(r["path"]), r["episodes"], r["seed"], r["mode"]) for r in recs})
    for folder, episodes, seed, mode in keys:
        sub = [r for r in recs if (cell_folder(r["path"]), r["episodes"], r["seed"], r["mode"])
               == (folder, episodes, seed, mode)]
        rows.append({"kind": "literature", "what": f"{COMMANDS[folder.rpartition('/')[2]]}: {len(sub)} cells",
                     "command": cell_command(folder, episodes, seed, mode),
                     "git_commit": ", ".join(sorted({r['git_commit'] for r in sub})), "git_dirty": None,
                     "wall_s": float(np.nansum([r["seconds"] for r in sub])), "link": f"{folder}/"})
    return rows
