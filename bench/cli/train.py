"""``bench list`` (what can be run) and ``bench run`` (train a defense on a game)."""
from __future__ import annotations

from typing import Optional

import typer
from rich.table import Table

import games
from attacks import ATTACKS
from bench.cli.display import console, print_summary, progress_bar
from bench.cli.options import parse_overrides
from bench.core.families import PRESETS, family
from bench.core.specs import SCHEMES
from bench.core.errors import BenchError
from bench.core.store import default_root
from defenses import DEFENSES


def list_cmd() -> None:
    """Games, defenses, attacks and presets."""
    table = Table("game", "family", "obs", "act", "zero-sum", "description")
    for gid, s in sorted(games.all_specs().items()):
        table.add_row(gid, s.family, str(s.obs_sizes[0]), str(s.action_sizes[0]), str(s.zero_sum), s.description)
    console.print(table)
    console.print(f"defenses: {', '.join(DEFENSES.names())}")
    console.print(f"attacks:  {', '.join(ATTACKS.names())}")
    console.print(f"presets:  {', '.join(PRESETS)}")
    console.print(f"policy specs: {', '.join(f'{name}:...' for name in SCHEMES.names())} (e.g. zoo:sumo_ants:v1:0, "
                  "adv:guo2021:kick_and_defend, lit:patrol2023:you_shall_not_pass:minimax:1, "
                  "lit:retrained:kick_and_defend:guo2021:0; `bench literature list` lists every lit: spec)")


def run(
    defense: str = typer.Option(..., help="defense name (bench list)"),
    game: str = typer.Option(..., help="game id (bench list)"),
    seed: int = typer.Option(0, help="master seed"),
    preset: str = typer.Option("small", help="smoke | small | paper"),
    set_: list[str] = typer.Option([], "--set", help="override, e.g. --set defense.pool_size=2"),
    resume: bool = typer.Option(False, help="continue an existing run from its last complete iteration"),
    init: Optional[str] = typer.Option(None, help="MuJoCo only: zoo:v<N> starts every pool member from the seat's "
                                       "zoo agent of version N (the presets' default: zoo:v1); none trains from "
                                       "scratch. Same as --set learner.init=..."),
) -> None:
    """Train a defense on a game; exports victims/player_<p> and prints the cost summary."""
    from bench.jobs.training import build_config, train

    overrides = parse_overrides(set_)
    if init is not None:
        if game in games.all_specs() and not family(game).zoo:
            raise BenchError(f"--init starts from pretrained zoo agents, which exist only for MuJoCo games, not {game}")
        overrides["learner.init"] = None if init.strip().lower() in ("none", "null") else init
    cfg = build_config(game, defense, seed, preset, overrides)
    with progress_bar() as progress:
        task = progress.add_task(f"{defense} on {game} (seed {seed})", total=cfg.max_iterations)
        rid, summary = train(cfg, default_root(), resume=resume,
                             on_iteration=lambda t, row: progress.update(task, completed=t + 1))
        progress.update(task, completed=summary["iterations"], total=summary["iterations"])
    print_summary(rid, summary)
