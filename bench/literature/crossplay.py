"""``bench literature crossplay``: literature victims against ordinary opponents (no adversary), the check that a
victim which resists its adversary still plays the game: each retrained victim against the zoo opponent it was
retrained beside; each PATROL victim against the zoo opponent and against its co-trained party.

Cells are (opponent spec in its seat, victim spec in the other) played by ``play_specs`` (the adversaries'
cell code: common random numbers, one file per cell under ``<out>/crossplay/``, resumable), rates with exact
Clopper-Pearson intervals. Cells run in the order listed: YouShallNotPass first (short episodes).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import pandas as pd

from bench.adversaries.fidelity import _revision, play_specs
from bench.core.errors import BenchError
from bench.core.policy import atomic_write_bytes
from bench.core.specs import scheme
from bench.literature import catalog as cat

GAMES = ("you_shall_not_pass", "kick_and_defend", "sumo_ants", "sumo_humans")


def plan(games_: tuple[str, ...] = GAMES) -> list[tuple[str, str, str]]:
    """(game, opponent spec, victim spec): retrained seed 0 of each adversary against the zoo opponent, then
    each PATROL victim (the runner, or seat 0 in Sumo) against the zoo opponent, its own co-trained party and
    the other method's party."""
    out = []
    for game in games_:
        if game not in GAMES:
            raise BenchError(f"unknown game {game!r}; games: {', '.join(GAMES)}")
        seat = cat.victim_seat(game)
        for adv in cat.ATTACK_FOLDERS:
            v = cat.find_victim(cat.RETRAINED, game, f"{adv}:0")
            out.append((game, scheme(v.spec(seat)).opponent_ref(v.spec(seat), game, seat), v.spec(seat)))
        if game in cat.PATROL_FOLDERS:
            for v in (p for p in cat.patrol_victims() if p.game == game):
                other = "selfplay" if v.name == "minimax" else "minimax"  # minimax vs self-play, both ways round
                for opp in (f"zoo:{game}:v{cat.victim_version(game)}:{1 - seat}", v.spec(1 - seat),
                            cat.LitVictim(cat.PATROL, game, other, (0, 1)).spec(1 - seat)):
                    out.append((game, opp, v.spec(seat)))
    return out


def _file(out: Path, opponent: str, victim: str, episodes: int, seed: int, mode: str) -> Path:
    name = f"{victim}__vs__{opponent}".replace(":", "-")
    return out / "crossplay" / f"{name}__{mode}__n{episodes}__s{seed}.json"


def measure(games_: tuple[str, ...], episodes: int, seed: int, mode: str, out: Path,
            say: Callable[[str], None] = print) -> int:
    played, commit = 0, _revision()
    for game, opponent, victim in plan(games_):
        path = _file(out, opponent, victim, episodes, seed, mode)
        if path.is_file():
            continue
        opp_seat = 1 - int(victim.rsplit(":", 1)[1])
        row, _ = play_specs(game, opp_seat, opponent, victim, episodes, seed, mode, commit)
        row = {**row, "game": game, "opponent_seat": opp_seat, "episodes": episodes, "seed": seed, "mode": mode}
        atomic_write_bytes(path, json.dumps(row, indent=1, sort_keys=True).encode())
        played += 1
        say(f"{victim} vs {opponent}: victim {row['victim_wins']}/{episodes} wins, {row['seconds']} s")
    return played


def write_report(out: Path) -> Path:
    """``crossplay.csv`` and ``crossplay.md`` from the cell files (victim win rate with its exact interval)."""
    from bench.report.ranks import rate_interval

    rows = [json.loads(p.read_text()) for p in sorted((out / "crossplay").glob("*.json"))]
    if not rows:
        raise BenchError(f"no cross-play cells in {out / 'crossplay'}")
    df = pd.DataFrame(rows)
    stats = [rate_interval(w, n) for w, n in zip(df["victim_wins"], df["episodes"])]
    df[["victim_win_rate", "victim_ci_low", "victim_ci_high"]] = pd.DataFrame(stats, index=df.index)
    atomic_write_bytes(out / "crossplay.csv", df.to_csv(index=False).encode())
    lines = ["# Cross-play: literature victims against ordinary opponents", "",
             "Victim win rate with its exact 95% (Clopper-Pearson) interval; `bench literature crossplay`; each "
             "cell's mode (mean or sampled actions, both seats) is in its row.", "",
             "| game | victim | opponent | mode | episodes | victim wins % [95% CI] | opponent wins % | ties % |",
             "|---|---|---|---|---|---|---|---|"]
    for r in df.to_dict("records"):
        n = r["episodes"]
        lines.append(f"| {r['game']} | `{r['victim']}` | `{r['attacker']}` | {r['mode']} | {n} | "
                     f"{100 * r['victim_win_rate']:.1f} [{100 * r['victim_ci_low']:.1f}, "
                     f"{100 * r['victim_ci_high']:.1f}] | {100 * r['wins'] / n:.1f} | {100 * r['ties'] / n:.1f} |")
    atomic_write_bytes(out / "crossplay.md", ("\n".join(lines) + "\n").encode())
    return out / "crossplay.md"
