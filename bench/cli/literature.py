"""``bench literature import|list|control|crossplay``; ``bench.cli.app`` mounts ``literature_app`` under the
``bench`` command."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from bench.core.errors import BenchError

literature_app = typer.Typer(help="Defended victims from the literature (PATROL 2023's minimax and self-play "
                             "victims, Guo et al. 2021's retrained victims): import them safely, play them.",
                             no_args_is_help=True)


@literature_app.command("import")
def import_cmd(
    path: Path = typer.Argument(..., help="A clone of github.com/Henrygwb/rl_robust_minimax or "
                                "github.com/nuwuxian/rl_adv_valuediff, or a folder holding both clones."),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder (default: $BENCH_LIT_DIR, else "
                                       "<results>/literature_policies)."),
) -> None:
    """Convert the original model / obs_rms / .npy / .pkl files into safe policy files; a pickle naming anything
    but arrays and the few library names these files use is refused before anything in it runs."""
    from bench.literature.importer import import_tree

    for stem in import_tree(path, out, say=typer.echo):
        typer.echo(f"wrote {stem}.{{safetensors,json}}")


@literature_app.command("list")
def list_cmd() -> None:
    """Every literature victim's spec, seat by seat, and whether it is imported."""
    from bench.literature.catalog import victims
    from bench.literature.importer import lit_dirs

    for v in victims():
        for seat in v.seats:
            found = any((d / f"{v.stem(seat)}.json").is_file() for d in lit_dirs())
            typer.echo(f"{v.spec(seat):55s} {'imported' if found else 'not imported'}")


def _check_play(episodes: int, seed: int, mode: str) -> None:
    """The play options every measuring command shares."""
    if episodes < 1 or seed < 0 or mode not in ("sampled", "mean"):
        raise BenchError(f"--episodes >= 1, --seed >= 0 and --mode sampled|mean, got {episodes}, {seed}, {mode!r}")


@literature_app.command("control")
def control_cmd(
    episodes: int = typer.Option(500, "--episodes", help="Episodes per cell."),
    seed: int = typer.Option(0, "--seed", help="Play seed: episode e of every cell is seeded from (seed, e)."),
    mode: str = typer.Option("sampled", "--mode", help="sampled | mean: every seat's actions."),
    games_: Optional[str] = typer.Option(None, "--games", help="Comma list of games (default: all four, "
                                         "cheapest first)."),
    advs: Optional[str] = typer.Option(None, "--adversaries", help="Comma list of guo2021, gleave2020 (default "
                                       "both; one per process to share the work)."),
    out: Path = typer.Option(Path("results/literature_victims"), "--out", help="Folder of cells/, "
                             "positive_control.csv and .md."),
    report_only: bool = typer.Option(False, "--report-only", help="Rewrite the table from cells/, play nothing."),
) -> None:
    """The positive control: each retrained victim against the adversary it was retrained against, beside the
    zoo victim on the same episode seeds; resumable (one file per cell under cells/)."""
    from bench.literature.catalog import ATTACK_FOLDERS
    from bench.literature.control import GAME_ORDER, measure, write_report

    chosen = [g for g in (games_.split(",") if games_ else GAME_ORDER) if g]
    _check_play(episodes, seed, mode)
    if not report_only:
        measure(chosen, episodes, seed, mode, out, say=typer.echo,
                advs=[a for a in (advs.split(",") if advs else ATTACK_FOLDERS) if a])
    typer.echo(f"wrote {write_report(out, episodes, seed, mode)}")


@literature_app.command("crossplay")
def crossplay_cmd(
    episodes: int = typer.Option(500, "--episodes", help="Episodes per cell."),
    seed: int = typer.Option(0, "--seed", help="Play seed (common random numbers across cells)."),
    mode: str = typer.Option("sampled", "--mode", help="sampled | mean: every seat's actions."),
    games_: Optional[str] = typer.Option(None, "--games", help="Comma list of games (default all four)."),
    out: Path = typer.Option(Path("results/literature_victims"), "--out", help="Folder of crossplay/ and "
                             "crossplay.{csv,md}."),
    report_only: bool = typer.Option(False, "--report-only", help="Rewrite the table, play nothing."),
) -> None:
    """Literature victims against ordinary opponents (zoo, co-trained party); resumable, one file per cell."""
    from bench.literature.crossplay import GAMES, measure, write_report

    _check_play(episodes, seed, mode)
    if not report_only:
        measure(tuple(g for g in (games_.split(",") if games_ else GAMES) if g), episodes, seed, mode, out,
                say=typer.echo)
    typer.echo(f"wrote {write_report(out)}")
