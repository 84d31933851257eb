"""``bench zoo import`` and ``bench zoo fidelity``; ``bench.cli.app`` mounts ``zoo_app`` under the ``bench`` command."""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Optional

import typer

from bench.core.errors import BenchError
from bench.zoo.catalog import GAMES, parse_name

zoo_app = typer.Typer(help="The original agent-zoo policies: convert them to safe files, measure how they play.",
                      no_args_is_help=True)


def _zoo_files(path: Path) -> list[Path]:
    """``path`` itself, or every recognised zoo file in the folder ``path`` (others are skipped)."""
    if path.is_dir():
        found = []
        for p in sorted(path.iterdir()):
            if p.suffix in (".npy", ".pkl"):
                try:
                    parse_name(p)
                    found.append(p)
                except BenchError:
                    typer.echo(f"skipped {p.name}: not a zoo file of a game in this project")
        if not found:
            raise BenchError(f"no agent-zoo files in {path}")
        return found
    if not path.exists():
        raise BenchError(f"zoo file not found: {path}")
    return [path]


@zoo_app.command("import")
def import_cmd(
    path: Path = typer.Argument(..., help="An agent-zoo .npy or .pkl file, or a folder of them."),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder (default results/zoo_policies/<game>)."),
) -> None:
    """Convert original zoo parameter files into the project's safe policy files (safetensors + JSON)."""
    from bench.zoo.files import import_zoo_file

    for f in _zoo_files(path):
        stem = import_zoo_file(f, out)
        meta = json.loads(stem.with_suffix(".json").read_text())
        typer.echo(f"{f.name} -> {stem}.{{safetensors,json}} ({meta['game']}, seats {meta['players']}, "
                   f"{meta['kind']}, v{meta['zoo_version']})")


def _versions(text: str) -> list[int] | None:
    """``all`` -> None (every version a game has), else a comma list of version numbers."""
    if text.strip().lower() == "all":
        return None
    try:
        return [int(v.strip().removeprefix("v")) for v in text.split(",") if v.strip()]
    except ValueError:
        raise BenchError(f"--versions must be 'all' or a comma list such as 1,2, got {text!r}") from None


@zoo_app.command("fidelity")
def fidelity_cmd(
    episodes: int = typer.Option(500, "--episodes", help="Episodes of v1 against v1, per game."),
    other_episodes: int = typer.Option(200, "--other-episodes", help="Episodes of each other version (vN "
                                       "against vN) and of each swapped-sides run."),
    versions: str = typer.Option("all", "--versions", help="'all' (every version a game has) or e.g. '1,2'."),
    games: Optional[list[str]] = typer.Option(None, "--games", help=f"Games (repeatable; default all: "
                                                                      f"{', '.join(GAMES)})."),
    seed: int = typer.Option(0, "--seed"),
    deterministic: bool = typer.Option(False, "--deterministic/--stochastic",
                                       help="Mean actions, or sampled actions as the original agents played."),
    max_cycles: Optional[int] = typer.Option(None, "--max-cycles", help="Shorter episodes (smoke runs)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Processes per job (default: CPU count)."),
    physics: str = typer.Option("mujoco131", "--physics", help="mujoco131 (the games' default: MuJoCo 1.31 "
                                "masses, those the agents trained with), mujoco4 (current MuJoCo's masses), or "
                                "both (one run of each, in one report)."),
    swap_sides: bool = typer.Option(True, "--swap-sides/--no-swap-sides", help="Also play the Sumo games with "
                                    "the start sides swapped (tells a seat's advantage from a side's)."),
    out: Path = typer.Option(Path("results/zoo"), "--out", help="Folder for fidelity.md and fidelity.csv."),
) -> None:
    """Zoo vN against zoo vN in every game, per seat: outcomes with 95% intervals, episode length, end reasons,
    observation drift, and the Sumo seat asymmetry (value heads, swapped sides)."""
    from bench.zoo.fidelity import PHYSICS, measure
    from bench.zoo.fidelity_report import write_report

    chosen = [g for item in (games or list(GAMES)) for g in item.split(",") if g]
    kwargs = {"max_cycles": max_cycles} if max_cycles else {}
    modes = PHYSICS if physics == "both" else (physics,)
    results = measure(chosen, episodes, seed, _versions(versions), deterministic, kwargs, workers, modes,
                      other_episodes, swap_sides)
    command = "bench zoo " + " ".join(sys.argv[sys.argv.index("fidelity"):]) if "fidelity" in sys.argv else \
        f"bench zoo fidelity --episodes {episodes} --games {','.join(chosen)}"
    csv, md = write_report(results, out, command, "deterministic" if deterministic else "stochastic", seed)
    typer.echo(f"wrote {md} and {csv}")
