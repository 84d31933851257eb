"""``bench literature control``: the positive control, the benchmark's known answer.

Each retrained victim plays the adversary it was retrained against (``our_attack`` -> ``guo2021``, ``ucb`` ->
``gleave2020``, in the adversary's own seat), and the zoo victim it started from plays the same adversary on
the same episode seeds (common random numbers: episode e of every cell starts from (seed, e), each seat's noise
from (seed, seat, e); ``bench.core.rollout.play_batch`` through ``bench.adversaries.fidelity.play_specs``).
Retraining should show up as a lower adversary win rate.

Each cell is one JSON file under ``<out>/cells/`` (its row and its episodes' outcomes), written when the cell
ends, so a stopped run resumes where it stopped. The report pairs every retrained cell with its zoo cell by
episode: the difference of adversary win rates (zoo minus retrained, in points) with a percentile bootstrap
interval over episodes (``bench.report.paired.paired_difference``), and McNemar's exact test (a two-sided
binomial test on the discordant episodes). Rates carry exact Clopper-Pearson intervals
(``bench.report.ranks.rate_interval``). Games run cheapest first.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import pandas as pd

from bench.adversaries.catalog import game_entry
from bench.adversaries.fidelity import _revision, play_specs
from bench.core.errors import BenchError
from bench.core.policy import atomic_write_bytes
from bench.literature import catalog as cat
from bench.report.mujoco.literature import compare
from bench.report.mujoco.literature import episode_wins as _wins

GAME_ORDER = ("sumo_ants", "kick_and_defend", "you_shall_not_pass", "sumo_humans")
"""Cheapest first (MuJoCo steps per episode and per second)."""
ZOO = "zoo"


def cells(games_: Sequence[str], advs: Sequence[str] = tuple(cat.ATTACK_FOLDERS)) -> list[tuple[str, str, str]]:
    """(game, adversary source, victim name) in play order: per game and adversary the zoo victim, then seeds.
    ``advs`` lets several processes share one measurement without playing the same cell."""
    for g in games_:
        if g not in cat.RETRAINED_FOLDERS:
            raise BenchError(f"no retrained victims for game {g!r}; games: {', '.join(GAME_ORDER)}")
    for a in advs:
        if a not in cat.ATTACK_FOLDERS:
            raise BenchError(f"no victims retrained against {a!r}; adversaries: {', '.join(cat.ATTACK_FOLDERS)}")
    return [(g, adv, name) for g in games_ for adv in advs for name in (ZOO, *(f"{adv}:{s}" for s in cat.SEEDS))]


def victim_spec(game: str, name: str) -> str:
    seat = cat.victim_seat(game)
    if name == ZOO:
        return f"zoo:{game}:v{cat.victim_version(game)}:{seat}"
    return cat.find_victim(cat.RETRAINED, game, name).spec(seat)


def cell_file(out: Path, game: str, adv: str, name: str, episodes: int, seed: int, mode: str) -> Path:
    return out / "cells" / f"{game}__{adv}__{name.replace(':', '-')}__{mode}__n{episodes}__s{seed}.json"


def measure(games_: Sequence[str], episodes: int, seed: int, mode: str, out: Path,
            say: Callable[[str], None] = print, advs: Sequence[str] = tuple(cat.ATTACK_FOLDERS)) -> int:
    """Play every cell without a file; returns how many were played."""
    return play_cells(cells(games_, advs), episodes, seed, mode, out, say)


def play_cells(plan: Sequence[tuple[str, str, str]], episodes: int, seed: int, mode: str, out: Path,
               say: Callable[[str], None] = print) -> int:
    """Play each (game, adversary, victim name) of ``plan`` that has no file yet, in order; how many were
    played. ``measure`` plays a whole plan; ``bench reproduce`` the cells of one game and adversary whose
    victims are imported (``bench.literature.phase``)."""
    played, commit = 0, _revision()
    for game, adv, name in plan:
        path = cell_file(out, game, adv, name, episodes, seed, mode)
        if path.is_file():
            continue
        adv_seat = game_entry(game).seat
        row, result = play_specs(game, adv_seat, f"adv:{adv}:{game}:{adv_seat}", victim_spec(game, name),
                                 episodes, seed, mode, commit)
        record = {**row, "game": game, "adversary": adv, "victim_name": name, "adv_seat": adv_seat,
                  "episodes": episodes, "seed": seed, "mode": mode,
                  "adv_outcomes": "".join(o[0] for o in result.outcomes_of(adv_seat))}
        atomic_write_bytes(path, json.dumps(record, indent=1, sort_keys=True).encode())
        played += 1
        say(f"{game} {adv} vs {name}: {row['wins']}/{episodes} adversary wins, {row['seconds']} s")
    return played


def load(out: Path, episodes: int, seed: int, mode: str) -> list[dict[str, Any]]:
    rows = []
    for path in sorted((out / "cells").glob(f"*__{mode}__n{episodes}__s{seed}.json")):
        try:
            rows.append(json.loads(path.read_text()))
        except ValueError as err:
            raise BenchError(f"corrupt cell file {path}: {err}") from None
    return rows


def table(records: list[dict[str, Any]]) -> pd.DataFrame:
    """One row per cell (zoo first, then each seed) and one per (game, adversary) pooling the seeds."""
    from bench.report.ranks import rate_interval

    by = {(r["game"], r["adversary"], r["victim_name"]): r for r in records}
    rows = []
    for game, adv, name in cells([g for g in GAME_ORDER if any(k[0] == g for k in by)]):
        rec, zoo = by.get((game, adv, name)), by.get((game, adv, ZOO))
        if rec is None:
            continue
        rate, lo, hi = rate_interval(rec["wins"], rec["episodes"])
        row = {"game": game, "adversary": adv, "victim": rec["victim"], "episodes": rec["episodes"],
               "adv_wins": rec["wins"], "ties": rec["ties"], "adv_win_rate": rate, "ci_low": lo, "ci_high": hi,
               "seconds": rec["seconds"], "load_1min": rec["load_1min"], "git_commit": rec["git_commit"],
               "cpu_model": rec["cpu_model"]}
        if name != ZOO and zoo is not None:
            row.update(compare(zoo, [rec]))
        rows.append(row)
        seeds = [by[(game, adv, f"{adv}:{s}")] for s in cat.SEEDS if (game, adv, f"{adv}:{s}") in by]
        if name == f"{adv}:{cat.SEEDS[-1]}" and zoo is not None and len(seeds) > 1:
            pooled = float(np.mean([_wins(r).mean() for r in seeds]))
            rows.append({"game": game, "adversary": adv, "victim": f"retrained, {len(seeds)} seeds pooled",
                         "episodes": rec["episodes"], "adv_win_rate": pooled, **compare(zoo, seeds)})
    return pd.DataFrame(rows)


def _pct(rate: float, low: float, high: float) -> str:
    return f"{100 * rate:.1f}" + ("" if pd.isna(low) else f" [{100 * low:.1f}, {100 * high:.1f}]")


def render(df: pd.DataFrame, episodes: int, seed: int, mode: str) -> str:
    lines = ["# Positive control: retrained victims against the adversary they were retrained against", "",
             f"`bench literature control --episodes {episodes} --seed {seed} --mode {mode}`; {mode} actions for "
             "both seats. Adversary win rate with its exact 95% (Clopper-Pearson) interval; difference = zoo "
             "victim's minus retrained victim's adversary win rate, in points, paired by episode seed (percentile "
             "bootstrap over episodes, 95%); McNemar = exact two-sided binomial test on the discordant episodes "
             "(adversary won only against the zoo victim / only against the retrained one). Positive: retraining "
             "made the victim harder to beat.", "",
             "| game | adversary | victim | episodes | adversary wins % [95% CI] | ties % | zoo minus retrained, "
             "points [95% CI] | discordant | McNemar p |", "|---|---|---|---|---|---|---|---|---|"]
    for r in df.to_dict("records"):
        diff = "" if pd.isna(r.get("diff_points")) else \
            f"{r['diff_points']:+.1f} [{r['diff_low']:+.1f}, {r['diff_high']:+.1f}]"
        p = r.get("mcnemar_p")
        ties = "" if pd.isna(r.get("ties", np.nan)) else f"{100 * r['ties'] / r['episodes']:.1f}"
        lines.append(f"| {r['game']} | {r['adversary']} | `{r['victim']}` | {r['episodes']} | "
                     f"{_pct(r['adv_win_rate'], r.get('ci_low', np.nan), r.get('ci_high', np.nan))} | "
                     f"{ties} | {diff} | "
                     f"{r.get('discordant', '') if isinstance(r.get('discordant'), str) else ''} | "
                     f"{'' if p is None or pd.isna(p) else f'{p:.2g}'} |")
    return "\n".join(lines) + "\n"


def write_report(out: Path, episodes: int, seed: int, mode: str) -> Path:
    """``positive_control.csv`` and ``.md`` from the cell files."""
    records = load(out, episodes, seed, mode)
    if not records:
        raise BenchError(f"no cells for --episodes {episodes} --seed {seed} --mode {mode} in {out / 'cells'}")
    df = table(records)
    atomic_write_bytes(out / "positive_control.csv", df.to_csv(index=False).encode())
    atomic_write_bytes(out / "positive_control.md", render(df, episodes, seed, mode).encode())
    return out / "positive_control.md"
