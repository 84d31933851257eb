"""``zoo:<game>:v<N>[:<seat>]`` -> (Policy, game id, seat), for ``bench attack --victim``.

Files are looked up in, in order: ``BENCH_ZOO_DIR`` if set (original ``.npy`` / ``.pkl`` files or converted
safe files), then the safe files shipped with the package (``bench/zoo/agents``: gym-compete's agents converted
by ``tools/ship_zoo.py``, so every MuJoCo command works right after ``pip install``), then the user's converted
files under ``results/zoo_policies`` (written by ``bench zoo import``).
"""
from __future__ import annotations

import os
from pathlib import Path

from bench.core.errors import BenchError
from bench.core.policy import Policy, load_policy
from bench.zoo.catalog import GAMES, ZooEntry, entries_for, entry_for
from bench.zoo.files import DEFAULT_OUT, zoo_policy_from_file

REPO_ROOT = Path(__file__).resolve().parents[2]
SHIPPED_DIR = Path(__file__).resolve().parent / "agents"
"""gym-compete's agents as safe policy files, one folder per game (package data; licence notice beside them)."""
SPEC_FORM = "zoo:<game>:v<N>[:<seat>] (seat 0, 1, player_0, player_1 or a role name)"


def zoo_dirs() -> list[Path]:
    """Folders searched for zoo files, in order."""
    env = os.environ.get("BENCH_ZOO_DIR")
    first = [Path(env).expanduser()] if env else []
    return first + [SHIPPED_DIR, DEFAULT_OUT, REPO_ROOT / DEFAULT_OUT]


def _parse_seat(text: str, game: str) -> int:
    t = text.strip().lower()
    if t in ("0", "1"):
        return int(t)
    if t in ("player_0", "player_1"):
        return int(t[-1])
    roles = {"defender": "keeper"}
    for e in entries_for(game):
        if roles.get(t, t) == e.role and len(e.seats) == 1:
            return e.seats[0]
    raise BenchError(f"bad seat {text!r} in victim spec; expected {SPEC_FORM}")


def parse_victim_spec(spec: str, seat: int | None = None) -> tuple[str, int, int]:
    """(game, version, seat) from the spec string; ``seat`` (e.g. ``--player``) must agree with it."""
    parts = spec.split(":")
    if len(parts) not in (3, 4) or parts[0] != "zoo":
        raise BenchError(f"bad victim spec {spec!r}; expected {SPEC_FORM}")
    game = parts[1]
    if game not in GAMES:
        raise BenchError(f"no zoo agents for game {game!r}; games with zoo agents: {', '.join(GAMES)}")
    if not (parts[2][:1] == "v" and parts[2][1:].isdigit()):
        raise BenchError(f"bad version {parts[2]!r} in victim spec; expected {SPEC_FORM}")
    version = int(parts[2][1:])
    spec_seat = _parse_seat(parts[3], game) if len(parts) == 4 else None
    if spec_seat is not None and seat is not None and spec_seat != seat:
        raise BenchError(f"victim spec {spec!r} names seat {spec_seat} but seat {seat} was asked for")
    chosen = spec_seat if spec_seat is not None else seat
    if chosen is None:
        raise BenchError(f"victim spec {spec!r} needs a seat (0 or 1): {SPEC_FORM}")
    if chosen not in (0, 1):
        raise BenchError(f"seat must be 0 or 1, got {chosen}")
    return game, version, chosen


def find_zoo_file(entry: ZooEntry, version: int) -> Path | None:
    """The first original or converted file of ``entry`` at ``version`` in ``zoo_dirs()``, if any (a converted
    file is named by its ``.json``)."""
    stem = f"{entry.prefix}-v{version}"
    for d in zoo_dirs():
        for cand in (d / f"{stem}.npy", d / f"{stem}.pkl", d / f"{stem}.json", d / entry.game / f"{stem}.json"):
            if cand.is_file():
                return cand
    return None


def locate_victim(spec: str, seat: int | None = None) -> tuple[str, int, Path]:
    """The game, seat and file of the zoo agent ``spec`` names, checked against the catalog, nothing loaded."""
    game, version, chosen = parse_victim_spec(spec, seat)
    entry = entry_for(game, chosen)
    if version not in entry.versions:
        raise BenchError(f"{game} has zoo versions {', '.join(f'v{v}' for v in entry.versions)} for seat "
                         f"{chosen}, not v{version}")
    return game, chosen, require_zoo_file(entry, version)


def resolve_victim(spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
    """The frozen zoo victim named by ``spec``, its game id and the seat it plays."""
    game, chosen, path = locate_victim(spec, seat)
    if path.suffix == ".json":
        return load_policy(path.with_suffix("")), game, chosen
    policy, _ = zoo_policy_from_file(path)
    return policy, game, chosen


def require_zoo_file(entry: ZooEntry, version: int, context: str = "") -> Path:
    """``find_zoo_file``, or one BenchError line saying where zoo files come from."""
    path = find_zoo_file(entry, version)
    if path is None:
        where = ", ".join(str(d) for d in zoo_dirs())
        raise BenchError(f"{context}zoo file {entry.prefix}-v{version} not found in {where}; the package ships "
                         f"gym-compete's agents in {SHIPPED_DIR} (restore them with `python tools/ship_zoo.py "
                         "ZOO_DIR`), or set BENCH_ZOO_DIR / run `bench zoo import` on the original files")
    return path
