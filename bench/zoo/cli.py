"""``bench zoo import`` and ``bench zoo fidelity``; the lead mounts ``zoo_app`` under the ``bench`` command."""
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


@zoo_app.command("fidelity")
def fidelity_cmd(
    episodes: int = typer.Option(200, "--episodes", help="Episodes per game."),
    games: Optional[list[str]] = typer.Option(None, "--games", help=f"Games (repeatable; default all: "
                                                                      f"{', '.join(GAMES)})."),
    seed: int = typer.Option(0, "--seed"),
    deterministic: bool = typer.Option(False, "--deterministic/--stochastic",
                                       help="Mean actions, or sampled actions as the original agents played."),
    max_cycles: Optional[int] = typer.Option(None, "--max-cycles", help="Shorter episodes (smoke runs)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Processes per game (default: CPU count)."),
    masses: str = typer.Option("port", "--masses", help="port: the games as built by default (current MuJoCo "
                               "masses); legacy: built with legacy_mass=True (the MuJoCo 1.31 capsule masses the "
                               "agents trained with); both: one run of each, in one report."),
    legacy_mass: bool = typer.Option(False, "--legacy-mass", help="Run the games with legacy_mass=True "
                                     "(same as --masses legacy; with --masses both, both are run)."),
    out: Path = typer.Option(Path("results/zoo"), "--out", help="Folder for fidelity.md and fidelity.csv."),
) -> None:
    """Zoo v1 against zoo v1 in every game: outcomes, episode length, observation drift vs the stored means."""
    from bench.zoo.fidelity import measure, write_report

    chosen = [g for item in (games or list(GAMES)) for g in item.split(",") if g]
    kwargs = {"max_cycles": max_cycles} if max_cycles else {}
    if legacy_mass and masses == "port":
        masses = "legacy"
    modes = ("port", "legacy") if masses == "both" else (masses,)
    results = measure(chosen, episodes, seed, 1, deterministic, kwargs, workers, modes)
    command = "bench zoo " + " ".join(sys.argv[sys.argv.index("fidelity"):]) if "fidelity" in sys.argv else \
        f"bench zoo fidelity --episodes {episodes} --games {','.join(chosen)}"
    csv, md = write_report(results, out, command, "deterministic" if deterministic else "stochastic")
    typer.echo(f"wrote {md} and {csv}")
