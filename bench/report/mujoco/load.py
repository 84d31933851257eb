"""The MuJoCo load step: the family's runs, plus its attack runs and cross-play records, as tidy frames (for
Table 2, Figure 1, Table 3 and the MuJoCo robustness table), and the provenance rows of its attacks and
cross-play for the HTML index.

Attack runs live beside their victim (``runs/<id>/attacks/<attack_id>/``) or, for victims that are no run
(zoo agents, policy files), under ``attacks/<victim tag>/<attack_id>/``: ``summary.json`` (written last, so a
folder without it is an attack in flight, counted and left out) and ``curve.csv`` (rows ``step``,
``attacker_win``, ``victim_win``, ``tie``, ``episodes``). Summary keys read: ``attack``, ``objective``,
``victim_seat`` (or ``victim_player``), ``attack_seed`` (or ``seed``), ``baseline_win`` (the victim's original
opponent's win rate against it), ``attacker_win``, ``samples``, ``train_s`` + ``eval_s``; the defense and victim
seed come from the victim's run (the layout and keys are ``attacks.schema``'s). Cross-play records are ``eval/<game>/<pairing>.json`` (``bench.evaluate.crossplay``). Nothing here computes a
statistic; a file that does not parse, or misses a key the report needs, is a BenchError naming it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from bench.core.errors import BenchError
from bench.core.store import read_csv, read_json
from bench.report.basics import family_of, number
from bench.report.basics import field as need
from bench.report.mujoco.literature import literature_provenance, load_literature, read_cells
from bench.report.mujoco.transfer import load_transfer, victim_digest
from bench.report.runs import Finished, StoredRuns, runs_of

ATTACK_KEYS = ("victim_id", "game", "defense", "victim_seed", "victim_seat", "attack", "objective", "attack_seed",
               "attack_id")
"""Columns that identify one attack run in the attack and curve frames."""
ATTACK_COLUMNS = (*ATTACK_KEYS, "attacker_win", "victim_win", "tie", "episodes", "baseline_win", "steps", "wall_s",
                  "path", "git_commit", "victim_digest")
CURVE_COLUMNS = ("step", "attacker_win", "victim_win", "tie", "episodes")
CROSSPLAY_COLUMNS = ("game", "preset", "pairing", "run_0", "defense_0", "seed_0", "run_1", "defense_1", "seed_1",
                     "battles", "wins", "ties", "losses", "samples", "wall_s", "git_commit", "command", "path")


@dataclass(frozen=True)
class MujocoData:
    """The MuJoCo parts of the report, as frames."""

    runs: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The finished MuJoCo runs (``bench.report.runs``'s rows of this family): Table 2's input."""
    metrics: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Every run's metric rows (``StoredRuns.metrics``); Table 2 reads those of its runs."""
    attacks: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=list(ATTACK_COLUMNS)))
    """One row per finished attack run on a MuJoCo victim."""
    curves: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=[*ATTACK_KEYS, *CURVE_COLUMNS]))
    """``curve.csv`` rows of those attacks, with ATTACK_KEYS."""
    crossplay: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=list(CROSSPLAY_COLUMNS)))
    """One row per stored cross-play pairing between two finished runs."""
    provenance: tuple[dict[str, Any], ...] = ()
    """What made each attack and cross-play result (``bench.report.provenance``'s columns)."""
    attacks_in_flight: int = 0
    """Attack folders without ``summary.json``, left out."""
    videos: tuple[str, ...] = ()
    """``videos/*.{gif,mp4}`` made by ``bench render``, relative to the results root."""
    transfer: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The published adversaries against every run's victim and the zoo victim (``bench.report.mujoco.transfer``)."""
    literature: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The literature victims' cells (``bench literature control|crossplay``), zoo reference first
    (``bench.report.mujoco.literature``)."""


# -- attacks -------------------------------------------------------------------------------------------------
def _first(data: dict[str, Any], keys: tuple[str, ...], path: Path) -> Any:
    for key in keys:
        if key in data and data[key] is not None:
            return data[key]
    raise BenchError(f"corrupt file {path}: missing key {' or '.join(repr(k) for k in keys)}")


def attack_record(summary: dict[str, Any], victim: dict[str, Any], folder: Path, root: Path) -> dict[str, Any]:
    """One finished attack as a row: its keys (victim from the run, the rest from the summary) and finals."""
    path = folder / "summary.json"
    params = summary.get("params") if isinstance(summary.get("params"), dict) else {}
    seat = int(number(_first(summary, ("victim_seat", "victim_player"), path), path, "victim_seat"))
    return {**victim, "attack": str(need(summary, "attack", path)),
            "objective": str(summary.get("objective") or params.get("objective") or "own"),
            "victim_seat": seat, "victim_digest": victim_digest(folder.parent.parent, seat),
            "attack_seed": int(number(_first(summary, ("attack_seed", "seed"), path), path, "seed")),
            "attack_id": folder.name, "attacker_win": number(summary.get("attacker_win"), path, "attacker_win"),
            "victim_win": number(summary.get("victim_win"), path, "victim_win"),
            "tie": number(summary.get("tie"), path, "tie"), "episodes": number(summary.get("episodes"), path, "episodes"),
            "baseline_win": number(summary.get("baseline_win"), path, "baseline_win"),
            "steps": number(summary.get("samples", summary.get("step")), path, "samples"),
            "wall_s": _attack_wall(summary, path), "path": folder.relative_to(root).as_posix(),
            "git_commit": _commit(folder)}


def _attack_wall(summary: dict[str, Any], path: Path) -> float:
    """Training plus evaluation seconds (``train_s + eval_s``), or ``wall_s`` where an attack records it."""
    if summary.get("wall_s") is not None:
        return number(summary["wall_s"], path, "wall_s")
    return number(summary.get("train_s"), path, "train_s") + number(summary.get("eval_s"), path, "eval_s")


def _commit(folder: Path) -> str:
    meta = folder / "meta.json"
    return str(read_json(meta).get("git_commit", "unknown")) if meta.is_file() else "unknown"


def read_curve(folder: Path, keys: dict[str, Any]) -> pd.DataFrame:
    """The attack's curve rows with its keys; a curve without ``step`` or ``attacker_win`` is corrupt."""
    curve = read_csv(folder / "curve.csv")
    for column in ("step", "attacker_win"):
        if column not in curve.columns:
            raise BenchError(f"corrupt file {folder / 'curve.csv'}: no {column!r} column")
    for column in CURVE_COLUMNS:
        if column not in curve.columns:
            curve[column] = math.nan
    return curve[list(CURVE_COLUMNS)].assign(**keys)[[*keys, *CURVE_COLUMNS]]


def _attack_folders(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []


def load_attacks(victims: list[tuple[Path, dict[str, Any]]], root: Path) -> tuple[pd.DataFrame, pd.DataFrame, int]:
    """Finished attacks under each (attack folder, victim keys); the last value counts those in flight."""
    rows: list[dict[str, Any]] = []
    curves: list[pd.DataFrame] = []
    in_flight = 0
    for folder, victim in victims:
        for sub in _attack_folders(folder):
            if not (sub / "summary.json").is_file():
                in_flight += 1
                continue
            summary = read_json(sub / "summary.json")
            if not isinstance(summary, dict):
                raise BenchError(f"corrupt file {sub / 'summary.json'}: not an object")
            row = attack_record(summary, victim, sub, root)
            if math.isnan(row["attacker_win"]):
                raise BenchError(f"corrupt file {sub / 'summary.json'}: missing key 'attacker_win'")
            rows.append(row)
            if (sub / "curve.csv").is_file():
                curves.append(read_curve(sub, {k: row[k] for k in ATTACK_KEYS}))
    attacks = pd.DataFrame(rows, columns=list(ATTACK_COLUMNS))
    curve = pd.concat(curves, ignore_index=True) if curves else MujocoData().curves
    return attacks, curve, in_flight


def run_victim(finished: Finished) -> dict[str, Any]:
    config = finished.config
    return {"victim_id": finished.run.id, "game": str(config["game"]), "defense": str(config["defense"]),
            "victim_seed": int(config["seed"])}


def zoo_victims(root: Path) -> list[tuple[Path, dict[str, Any]]]:
    """Victims that are no run (``attacks/<tag>/``): defense ``zoo`` for zoo agents, else ``file``; the game
    comes from their attacks' summaries."""
    out = []
    for tag in _attack_folders(root / "attacks"):
        game = None
        for sub in _attack_folders(tag):
            if (sub / "summary.json").is_file():
                game = read_json(sub / "summary.json").get("game")
                break
        if game is None or family_of(str(game)) != "mujoco":
            continue
        kind = "zoo" if tag.name.startswith("zoo") else "file"
        out.append((tag, {"victim_id": tag.name, "game": str(game), "defense": kind, "victim_seed": 0}))
    return out


# -- cross-play --------------------------------------------------------------------------------------------
def crossplay_record(path: Path, root: Path) -> dict[str, Any]:
    data = read_json(path)
    if not isinstance(data, dict):
        raise BenchError(f"corrupt eval file {path}: not an object")
    seats = [need(data, key, path) for key in ("seat0", "seat1")]
    row = {"game": str(need(data, "game", path)), "preset": str(data.get("preset", "unknown")),
           "pairing": str(need(data, "pairing", path)), "samples": number(data.get("samples"), path, "samples"),
           "wall_s": number(data.get("wall_s"), path, "wall_s"), "git_commit": str(data.get("git_commit", "unknown")),
           "command": str(data.get("command", "")), "path": path.relative_to(root).as_posix()}
    for i, seat in enumerate(seats):
        row.update({f"run_{i}": str(need(seat, "run_id", path)), f"defense_{i}": str(need(seat, "defense", path)),
                    f"seed_{i}": int(number(need(seat, "seed", path), path, "seed"))})
    for key in ("battles", "wins", "ties", "losses"):
        value = number(need(data, key, path), path, key)
        if math.isnan(value) or value < 0:
            raise BenchError(f"corrupt eval file {path}: {key!r} is {value!r}")
        row[key] = int(value)
    if row["wins"] + row["ties"] + row["losses"] != row["battles"]:
        raise BenchError(f"corrupt eval file {path}: wins + ties + losses != battles")
    return row


def load_crossplay(root: Path, run_ids: set[str]) -> pd.DataFrame:
    """Every stored pairing of MuJoCo games between two runs that are still there and finished."""
    rows = []
    folder = root / "eval"
    for game_dir in sorted(p for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []:
        if family_of(game_dir.name) != "mujoco":
            continue
        for path in sorted(game_dir.glob("*.json")):
            row = crossplay_record(path, root)
            if row["run_0"] in run_ids and row["run_1"] in run_ids:
                rows.append(row)
    return pd.DataFrame(rows, columns=list(CROSSPLAY_COLUMNS))


# -- provenance --------------------------------------------------------------------------------------------
def attack_provenance(attacks: pd.DataFrame) -> list[dict[str, Any]]:
    rows = []
    for a in attacks.to_dict("records"):
        where = f"--run {a['victim_id']}" if a["defense"] not in ("zoo", "file") else f"(victim {a['victim_id']})"
        rows.append({"kind": "attack", "what": f"{a['victim_id']}/{a['attack_id']}",
                     "command": f"bench attack {where} --player {a['victim_seat']} --attack {a['attack']} "
                                f"--seed {a['attack_seed']}",
                     "git_commit": a["git_commit"], "git_dirty": None, "wall_s": a["wall_s"], "link": f"{a['path']}/"})
    return rows


def crossplay_provenance(crossplay: pd.DataFrame) -> list[dict[str, Any]]:
    rows = []
    for (game, preset), sub in crossplay.groupby(["game", "preset"], sort=True):
        commits = sorted(set(sub["git_commit"]))
        rows.append({"kind": "eval", "what": f"cross-play {game} ({preset}): {len(sub)} pairings, "
                                             f"{int(sub['battles'].sum())} battles",
                     "command": str(sub["command"].iloc[0]), "git_commit": ", ".join(commits), "git_dirty": None,
                     "wall_s": float(sub["wall_s"].sum()), "link": f"eval/{game}/"})
    return rows


def load(root: Path, stored: StoredRuns) -> MujocoData:
    """The MuJoCo frames from the finished runs ``bench.report.runs`` read, plus the victims that are no run,
    the cross-play records, the literature victims' cells, and the provenance of the attacks, cross-play and
    cells."""
    mujoco = stored.of("mujoco")
    victims = [(f.run.path / "attacks", run_victim(f)) for f in mujoco] + zoo_victims(root)
    attacks, curves, in_flight = load_attacks(victims, root)
    crossplay = load_crossplay(root, {f.run.id for f in mujoco})
    cells = read_cells(root)
    videos = tuple(sorted(p.relative_to(root).as_posix() for p in (root / "videos").glob("*")
                          if p.suffix in (".gif", ".mp4"))) if (root / "videos").is_dir() else ()
    return MujocoData(runs=runs_of(stored.runs, "mujoco"), metrics=stored.metrics, attacks=attacks, curves=curves,
                      crossplay=crossplay, provenance=(*attack_provenance(attacks), *crossplay_provenance(crossplay),
                                                       *literature_provenance(cells)),
                      attacks_in_flight=in_flight, videos=videos, transfer=load_transfer(root),
                      literature=load_literature(cells))
