"""What made each result, for the HTML index: the command that makes it again, its commit, its wall seconds.

Rows of every kind share ``PROVENANCE_COLUMNS``. The runs and ``bench reproduce``'s records are read here, for
both game families; a family's load step adds the rows of what only it has (the MuJoCo attacks and cross-play,
``bench.report.mujoco.load``), and ``bench.report.build`` joins them in that order: reproductions, runs, then
the families' rows.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Iterable

import pandas as pd

from bench.core.store import read_json
from bench.report.basics import field as need
from bench.report.basics import number
from bench.report.runs import Finished

PROVENANCE_COLUMNS = ("kind", "what", "command", "git_commit", "git_dirty", "wall_s", "link")


def run_provenance(finished: Finished) -> dict[str, Any]:
    """The command that trains this run again, its commit, and its wall seconds (meta.json's start to end)."""
    run, config = finished.run, finished.config
    meta = read_json(run.file("meta.json")) if run.file("meta.json").is_file() else {}
    started, ended = meta.get("started"), meta.get("ended")
    wall = float(ended) - float(started) if isinstance(started, (int, float)) and isinstance(ended, (int, float)) \
        else math.nan
    command = (f"bench run --defense {config.get('defense')} --game {config.get('game')} --seed {config.get('seed')} "
               f"--preset {config.get('preset')}")
    return {"kind": "run", "what": run.id, "command": command, "git_commit": str(meta.get("git_commit", "unknown")),
            "git_dirty": meta.get("git_dirty"), "wall_s": wall, "link": f"runs/{run.id}/"}


def reproduce_provenance(root: Path) -> list[dict[str, Any]]:
    """``reproduce/*.json`` records written by ``bench reproduce`` (command, commit, wall seconds)."""
    rows = []
    for path in sorted((root / "reproduce").glob("*.json")) if (root / "reproduce").is_dir() else []:
        data = read_json(path)
        rows.append({"kind": "reproduce", "what": path.stem, "command": str(need(data, "command", path)),
                     "git_commit": str(data.get("git_commit", "unknown")), "git_dirty": data.get("git_dirty"),
                     "wall_s": number(data.get("wall_s"), path, "wall_s"), "link": f"reproduce/{path.name}"})
    return rows


def provenance(root: Path, finished: Iterable[Finished], *family_rows: Iterable[dict[str, Any]]) -> pd.DataFrame:
    """Every result's provenance row: reproductions, then runs, then each family's own rows."""
    rows = [*reproduce_provenance(root), *(run_provenance(f) for f in finished)]
    for more in family_rows:
        rows += list(more)
    return pd.DataFrame(rows, columns=list(PROVENANCE_COLUMNS))
