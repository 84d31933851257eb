"""``bench adversaries fidelity``: every published adversary against the zoo victim it was trained against and
every other zoo version of that seat, beside the zoo opponent on the same episodes.

A *cell* is (source, game, adversary seat, victim version, action mode). It plays ``episodes`` games with
``bench.core.vec_play.play`` on the batched twin (the project's batched payoff play; the CSV's ``play`` column
says which path played a row, since the committed rows before it were played on ParallelEnvs, whose floats
differ from the twin's while their counts agree within noise): episode e is seeded from (seed, e) and
each seat's action noise from (seed, seat, e). The *baseline* cell (source ``zoo``) puts the victim's ordinary
opponent, the zoo agent of the same version in the adversary's seat, on the same episode seeds (common random
numbers). ``mean`` plays every seat's mean action, ``sampled`` samples every seat's Gaussian. In the Sumo games
both seats are measured (the adversaries may have been trained in either). Each finished cell is appended to
``fidelity.csv`` at once, so a stopped run continues where it stopped; the Markdown report is rewritten from
the CSV after every cell.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import pandas as pd

from bench.adversaries.catalog import GAMES, SOURCES, SUMO, attack_seats, game_entry
from bench.core.errors import BenchError
from bench.core.specs import resolve_spec
from bench.core.store import source_revision

MODES = ("mean", "sampled")
KEY = ("source", "game", "adv_seat", "victim_version", "mode", "episodes", "seed")
BASELINE = "zoo"
PLAY_PATH = "batch"
"""``bench.core.vec_play.play``'s path for every cell (``vec_env``): the batched twin."""


@dataclass(frozen=True)
class Cell:
    source: str
    """An adversary source, or ``zoo`` for the baseline (the zoo agent of ``victim_version`` in the seat)."""
    game: str
    adv_seat: int
    victim_version: int
    mode: str
    episodes: int
    seed: int

    def key(self) -> tuple[Any, ...]:
        return tuple(getattr(self, k) for k in KEY)

    def attacker_spec(self) -> str:
        if self.source == BASELINE:
            return f"zoo:{self.game}:v{self.victim_version}:{self.adv_seat}"
        return f"adv:{self.source}:{self.game}:{self.adv_seat}"

    def victim_spec(self) -> str:
        return f"zoo:{self.game}:v{self.victim_version}:{1 - self.adv_seat}"


def victim_versions(game: str, victim_seat: int) -> tuple[int, ...]:
    """Zoo versions of the victim seat, the one the adversaries were trained against first."""
    from bench.zoo.catalog import entry_for

    trained = game_entry(game).victim_version
    return tuple(sorted(entry_for(game, victim_seat).versions, key=lambda v: (v != trained, v)))


def plan(games_: Sequence[str], sources: Sequence[str], modes: Sequence[str], episodes: int, seed: int
         ) -> list[Cell]:
    """Cells in the order they run, the most telling first, so a stopped run has measured what matters:
    the victim each adversary was trained against before the other versions; YouShallNotPass and KickAndDefend
    (the strongest adversaries) before the Sumo games; mean actions before sampled ones; in the Sumo games
    both seats before the other mode. Each baseline runs right before its sources."""
    cells = []
    for game in games_:
        g = game_entry(game)
        for seat in attack_seats(game):
            for version in victim_versions(game, 1 - seat):
                for m, mode in enumerate(modes):
                    rank = (version != g.victim_version, game in SUMO, m, seat != g.seat, list(games_).index(game),
                            version)
                    cells += [(rank, i, Cell(source, game, seat, version, mode, episodes, seed))
                              for i, source in enumerate((BASELINE, *sources))]
    return [c for *_, c in sorted(cells, key=lambda c: (c[0], c[1]))]


def play_cell(cell: Cell, commit: str = "") -> dict[str, Any]:
    """Play one cell; its CSV row (outcomes counted from the attacker's seat, and the victim's wins; ``commit``:
    the code that plays, read once when a measurement starts, since the checkout may move while it runs)."""
    row, _ = play_specs(cell.game, cell.adv_seat, cell.attacker_spec(), cell.victim_spec(), cell.episodes,
                        cell.seed, cell.mode, commit)
    return {**{k: getattr(cell, k) for k in KEY}, **row}


def play_specs(game: str, adv_seat: int, attacker_spec: str, victim_spec: str, episodes: int, seed: int,
               mode: str, commit: str = "") -> tuple[dict[str, Any], Any]:
    """``attacker_spec`` in ``adv_seat`` against ``victim_spec`` in the other seat (any policy specs): the row
    of counts, rate, exact interval and provenance, and the ``PlayResult`` with each episode's outcome (for
    callers that pair episodes across cells, e.g. ``bench literature control``)."""
    import torch

    from bench.core.outcomes import count, rate_interval
    from bench.core.vec_play import play

    torch.set_num_threads(1)
    attacker = resolve_spec(attacker_spec, adv_seat)[0]
    victim = resolve_spec(victim_spec, 1 - adv_seat)[0]
    pols = (attacker, victim) if adv_seat == 0 else (victim, attacker)
    start = time.perf_counter()
    result = play(game, {}, pols, episodes, seed, mode == "mean", PLAY_PATH)
    seconds = time.perf_counter() - start
    mine, theirs = count(result.outcomes_of(adv_seat)), count(result.outcomes_of(1 - adv_seat))
    wins, losses = mine.wins, mine.losses
    _, low, high = rate_interval(wins, episodes)
    return {"attacker": attacker_spec, "victim": victim_spec,
            "wins": wins, "losses": losses, "ties": episodes - wins - losses,
            "victim_wins": theirs.wins, "win_rate": wins / episodes, "ci_low": low, "ci_high": high,
            "mean_length": result.samples / episodes, "seconds": round(seconds, 1), "play": PLAY_PATH,
            "load_1min": round(os.getloadavg()[0], 2), "git_commit": commit or _revision(), **_machine()}, result


def _machine() -> dict[str, str]:
    """What a cell's floats depend on besides the code: the CPU model and the MuJoCo version (the same cell gave
    14/484/2 on two CPUs but 91 and 93 victim wins; counts agree within noise, trajectories do not)."""
    import mujoco

    from bench.machine import cpu_model

    return {"cpu_model": cpu_model(), "mujoco": mujoco.__version__}


def _revision() -> str:
    """The commit, marked ``+dirty`` where tracked files differ from it."""
    rev = source_revision()
    return f"{rev['git_commit']}{'+dirty' if rev['git_dirty'] else ''}"


def done_keys(csv: Path) -> set[tuple[Any, ...]]:
    """Keys of the cells already in ``csv`` (none if it does not exist)."""
    if not csv.is_file():
        return set()
    try:
        df = pd.read_csv(csv)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise BenchError(f"corrupt fidelity table {csv}: {err}") from None
    if not set(KEY) <= set(df.columns):
        raise BenchError(f"{csv} is not a fidelity table (columns {', '.join(KEY)} missing)")
    return {tuple(r) for r in df[list(KEY)].itertuples(index=False, name=None)}


def append_row(csv: Path, row: dict[str, Any]) -> None:
    """One finished cell at the end of ``csv`` (header written with the first). A table written before a column
    existed is rewritten once with that column, left empty in its old rows: they did not record it."""
    from bench.core.policy import atomic_write_bytes

    csv.parent.mkdir(parents=True, exist_ok=True)
    if csv.is_file():
        old = pd.read_csv(csv)
        if not set(row) <= set(old.columns):
            merged = pd.concat([old, pd.DataFrame([row])], ignore_index=True)
            atomic_write_bytes(csv, merged.to_csv(index=False).encode())
            return
        row = {c: row.get(c) for c in old.columns}
    pd.DataFrame([row]).to_csv(csv, mode="a", header=not csv.is_file(), index=False)


def check_options(games_: Sequence[str], sources: Sequence[str], modes: Sequence[str], episodes: int) -> None:
    for game in games_:
        game_entry(game)
    for source in sources:
        if source not in SOURCES:
            raise BenchError(f"unknown adversary source {source!r}; known: {', '.join(SOURCES)}")
    for mode in modes:
        if mode not in MODES:
            raise BenchError(f"unknown action mode {mode!r}; known: {', '.join(MODES)}")
    if episodes < 1:
        raise BenchError(f"--episodes must be >= 1, got {episodes}")


def measure(games_: Sequence[str], sources: Sequence[str], modes: Sequence[str], episodes: int, seed: int,
            csv: Path, after_cell: Callable[[dict[str, Any]], None] = lambda row: None) -> int:
    """Play every cell not yet in ``csv``, appending each; returns how many were played. Several processes may
    work on one table (e.g. one per game); a cell both happen to play is kept once by the report."""
    check_options(games_, sources, modes, episodes)
    played, commit = 0, _revision()
    for cell in plan(games_, sources, modes, episodes, seed):
        if cell.key() in done_keys(csv):  # read again per cell: another process may share the table
            continue
        row = play_cell(cell, commit)
        append_row(csv, row)
        played += 1
        after_cell(row)
    return played


ALL_GAMES = tuple(g.game for g in GAMES)
