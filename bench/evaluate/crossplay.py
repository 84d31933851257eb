"""``bench eval --game G``: cross-play of every defense's output policies on one game (the seed's Table 3).

Every finished run of the game exports one output policy per seat (``victims/player_{0,1}``). Method i's seat-0
policy plays method j's seat-1 policy, for every ordered pair of defenses (i = j included). A defense with
several seeds has several policies: the B battles of a defense pair are split evenly over its seed pairs
(``ceil(B / pairs)`` each), so a defense pair gets at least B battles whatever the number of seeds, and every
seed pair is played. One pairing (a seat-0 run against a seat-1 run) is one job over the executors; it plays
through the learner's ``play`` (vectorised for MuJoCo), so physics, policy loading and outcomes are the
project's. Jobs get policy *files* as bytes, never paths, so they need no shared filesystem (Ray) and this
process is the only writer: ``results/eval/<game>/<pairing>.json``, atomically, as each job finishes.

A stored pairing with the same battles and the same policies (sha256 of both weight files) is not replayed,
so an interrupted evaluation is resumed by running the same command again.
"""
from __future__ import annotations

import math
import tempfile
import time
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

import games
from bench.core.config import PRESETS, from_dict
from bench.core.errors import BenchError
from bench.core.exec.executors import Executor, Outcome
from bench.core.game_learner import make_learner
from bench.core.policy import load_policy
from bench.core.store import list_runs, read_json, source_revision, write_json
from defenses import DEFENSES
from games.players import PLAYERS

BATTLES = {"smoke": 4, "small": 100, "paper": 1200}
"""Battles per defense pair by preset (``paper``: the seed's Table 3, 1200 per pair)."""
FORMAT = "crossplay/1"


@dataclass(frozen=True)
class Entrant:
    """One finished run whose two exported output policies take part."""

    run_id: str
    defense: str
    seed: int
    path: Path
    config: dict[str, Any]
    sha256: tuple[str, str]
    """Weight checksums of ``victims/player_0`` and ``victims/player_1`` (a retrained run is a new entrant)."""

    def stem(self, seat: int) -> Path:
        return self.path / "victims" / PLAYERS[seat]

    def info(self, seat: int) -> dict[str, Any]:
        return {"run_id": self.run_id, "defense": self.defense, "seed": self.seed, "sha256": self.sha256[seat],
                "policy": f"runs/{self.run_id}/victims/{PLAYERS[seat]}"}


@dataclass(frozen=True)
class Pairing:
    """Seat 0 of ``first`` against seat 1 of ``second`` for ``battles`` episodes."""

    first: Entrant
    second: Entrant
    battles: int

    @property
    def name(self) -> str:
        return f"{self.first.run_id}--vs--{self.second.run_id}"

    @property
    def seed(self) -> int:
        """A play seed from the pairing's name alone, so a replay (or another executor) plays the same games."""
        return zlib.crc32(self.name.encode())


def eval_dir(game: str, root: Path) -> Path:
    return Path(root) / "eval" / game


def _checksum(stem: Path) -> str:
    meta_path = stem.with_suffix(".json")
    if not meta_path.is_file() or not stem.with_suffix(".safetensors").is_file():
        raise BenchError(f"run {stem.parents[1].name} has no exported policy {stem.name}")
    return str(read_json(meta_path).get("sha256", ""))


def entrants(game: str, preset: str | None, root: Path) -> list[Entrant]:
    """Finished runs of ``game`` (of ``preset`` where given), by defense then seed; unfinished ones are left out."""
    try:
        games.spec(game)
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None
    if preset is not None and preset not in PRESETS:
        raise BenchError(f"unknown preset {preset!r}; valid: {', '.join(PRESETS)}")
    found: list[Entrant] = []
    for run in list_runs(root):
        config = run.config()
        if config.get("game") != game or run.summary() is None:
            continue
        if preset is not None and config.get("preset") != preset:
            continue
        sums = (_checksum(run.victims / PLAYERS[0]), _checksum(run.victims / PLAYERS[1]))
        found.append(Entrant(run.id, str(config["defense"]), int(config["seed"]), run.path, config, sums))
    if not found:
        where = f" of preset {preset}" if preset else ""
        raise BenchError(f"no finished runs{where} of {game} under {Path(root) / 'runs'}")
    kwargs = {repr(sorted((e.config.get("game_kwargs") or {}).items())) for e in found}
    if len(kwargs) > 1:
        raise BenchError(f"the runs of {game} were trained with different game parameters (mixed presets?); "
                         "choose one with --preset")
    return sorted(found, key=lambda e: (_defense_rank(e.defense), e.seed, e.run_id))


def _defense_rank(defense: str) -> tuple[int, str]:
    names = DEFENSES.names()
    return (names.index(defense) if defense in names else len(names), defense)


def plan(found: list[Entrant], battles: int) -> list[Pairing]:
    """Every ordered defense pair, its battles split evenly over its seed pairs."""
    if battles < 1:
        raise BenchError(f"--battles must be >= 1, got {battles}")
    by_defense: dict[str, list[Entrant]] = {}
    for e in found:
        by_defense.setdefault(e.defense, []).append(e)
    out: list[Pairing] = []
    for first in by_defense.values():
        for second in by_defense.values():
            each = math.ceil(battles / (len(first) * len(second)))
            out += [Pairing(a, b, each) for a in first for b in second]
    return out


# -- the job (runs wherever the executor puts it) ------------------------------------------------------------
PolicyFiles = tuple[bytes, bytes]
"""A policy file pair as bytes: (``.safetensors``, ``.json``)."""


def policy_files(stem: Path) -> PolicyFiles:
    return stem.with_suffix(".safetensors").read_bytes(), stem.with_suffix(".json").read_bytes()


def _load(files: PolicyFiles, folder: Path, name: str) -> Any:
    """Write the pair to ``folder`` and load it through the public loader (which verifies the checksum)."""
    stem = folder / name
    stem.with_suffix(".safetensors").write_bytes(files[0])
    stem.with_suffix(".json").write_bytes(files[1])
    return load_policy(stem)


def play_pairing(config: dict[str, Any], files_0: PolicyFiles, files_1: PolicyFiles, battles: int,
                 seed: int) -> dict[str, Any]:
    """Play ``battles`` episodes of seat-0 policy ``files_0`` against seat-1 policy ``files_1`` with the learner
    of the run ``config`` (its game, game parameters and evaluation settings); seat 0's win/tie/loss counts.
    The learner starts from nothing (``init`` none): playing needs no starting point."""
    cfg = from_dict(config)
    learner_cfg = replace(cfg.learner, init=None) if hasattr(cfg.learner, "init") else cfg.learner
    learner = make_learner(cfg.game, cfg.game_kwargs, learner_cfg, "ppo")
    try:
        with tempfile.TemporaryDirectory(prefix="crossplay-") as tmp:
            pols = (_load(files_0, Path(tmp), "p0"), _load(files_1, Path(tmp), "p1"))
            tic = time.perf_counter()
            result = learner.play(pols[0], pols[1], battles, seed)
            wall = time.perf_counter() - tic
    finally:
        learner.close()
    counts = {o: sum(1 for x in result.outcomes if x == o) for o in ("win", "tie", "loss")}
    return {"battles": battles, "wins": counts["win"], "ties": counts["tie"], "losses": counts["loss"],
            "samples": int(result.samples), "wall_s": wall, "mean_return_0": float(result.returns[:, 0].mean()),
            "mean_return_1": float(result.returns[:, 1].mean())}


play_pairing.single_cpu = True  # type: ignore[attr-defined]  # plays in-process: one CPU per job


# -- storage -------------------------------------------------------------------------------------------------
def stored(path: Path) -> dict[str, Any] | None:
    """A stored pairing, or None where none is; a file that does not parse is a BenchError naming it."""
    if not path.is_file():
        return None
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise BenchError(f"corrupt eval file {path}: not a {FORMAT} record; delete it to replay that pairing")
    return data


def is_done(pairing: Pairing, data: dict[str, Any] | None) -> bool:
    """Done when the stored record played the same battles between the same two policy files."""
    if data is None:
        return False
    try:
        return (int(data["battles"]) == pairing.battles and data["seat0"]["sha256"] == pairing.first.sha256[0]
                and data["seat1"]["sha256"] == pairing.second.sha256[1])
    except (KeyError, TypeError, ValueError):
        return False


def record(game: str, preset: str | None, pairing: Pairing, counts: dict[str, Any]) -> dict[str, Any]:
    return {"format": FORMAT, "game": game, "preset": pairing.first.config.get("preset", preset),
            "pairing": pairing.name, "play_seed": pairing.seed,
            "seat0": pairing.first.info(0), "seat1": pairing.second.info(1),
            "game_kwargs": pairing.first.config.get("game_kwargs", {}), **counts,
            "command": f"bench eval --game {game}" + (f" --preset {preset}" if preset else ""),
            **source_revision(), "finished": time.time()}


@dataclass
class EvalReport:
    """What one ``bench eval`` did: pairings played now, found already done, and failures (one line each)."""

    played: int = 0
    reused: int = 0
    samples: int = 0
    play_s: float = 0.0
    wall_s: float = 0.0
    errors: list[str] = field(default_factory=list)


def evaluate(game: str, preset: str | None, battles: int | None, executor: Executor, root: Path,
             on_plan: Callable[[int, int], None] | None = None,
             on_done: Callable[[Pairing, dict[str, Any] | None, str | None], None] | None = None) -> EvalReport:
    """Cross-play on ``game``: plan, skip what is stored, play the rest over ``executor``, store each as it
    finishes. ``on_plan(total, left)`` once; ``on_done(pairing, record, error)`` per played pairing."""
    found = entrants(game, preset, root)
    preset_of = preset or str(found[0].config.get("preset", "small"))
    pairings = plan(found, battles if battles is not None else BATTLES.get(preset_of, BATTLES["small"]))
    folder = eval_dir(game, root)
    todo = [p for p in pairings if not is_done(p, stored(folder / f"{p.name}.json"))]
    if on_plan:
        on_plan(len(pairings), len(todo))
    report = EvalReport(reused=len(pairings) - len(todo))
    tasks = [(p.first.config, policy_files(p.first.stem(0)), policy_files(p.second.stem(1)), p.battles, p.seed)
             for p in todo]
    tic = time.perf_counter()
    for out in executor.imap_unordered(play_pairing, tasks):
        pairing = todo[out.index]
        data, error = _store(game, preset, pairing, folder, out)
        if error:
            report.errors.append(f"{pairing.name}: {error}")
        else:
            report.played += 1
            report.samples += int(data["samples"])
            report.play_s += float(data["wall_s"])
        if on_done:
            on_done(pairing, data, error)
    report.wall_s = time.perf_counter() - tic
    return report


def _store(game: str, preset: str | None, pairing: Pairing, folder: Path,
           out: Outcome) -> tuple[dict[str, Any] | None, str | None]:
    if not out.ok:
        return None, out.error
    data = record(game, preset, pairing, out.value)
    write_json(folder / f"{pairing.name}.json", data)
    return data, None
