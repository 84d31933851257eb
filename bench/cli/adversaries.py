"""``bench adversaries import|fidelity|drift|transfer``; ``bench.cli.app`` mounts ``adversaries_app`` under the
``bench`` command."""
from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Optional

import typer

from bench.core.errors import BenchError

PAPERS = ("No per-game win rate of the papers is quoted: none was findable (what was searched, and what the "
          "papers' abstracts claim: `results/adversaries/README.md`, \"The papers' own win rates\").",)
"""The report's section "What the papers report": a pointer to the search's record, which is not code."""

adversaries_app = typer.Typer(help="Published adversarial policies (Gleave 2020, Guo 2021, Wu 2021): import them "
                              "safely, measure them against the zoo victims.", no_args_is_help=True)


@adversaries_app.command("import")
def import_cmd(
    path: Path = typer.Argument(..., help="A clone of github.com/nuwuxian/rl_adv_valuediff (or its "
                                "MuJoCo/adv-agent folder)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder (default: $BENCH_ADV_DIR, else "
                                       "<results>/adversary_policies)."),
) -> None:
    """Convert the original model.pkl / model.npy and obs_rms.pkl files into safe policy files; a file that
    holds anything but arrays and the library's known names is refused before anything in it runs."""
    from bench.adversaries.importer import import_tree

    for stem in import_tree(path, out, say=typer.echo):
        typer.echo(f"wrote {stem}.{{safetensors,json}}")


def _split(items: Optional[list[str]], default: tuple[str, ...]) -> list[str]:
    return [x for item in (items or list(default)) for x in item.split(",") if x]


@adversaries_app.command("fidelity")
def fidelity_cmd(
    episodes: int = typer.Option(50, "--episodes", help="Episodes per cell (the committed report: 500)."),
    games: Optional[list[str]] = typer.Option(None, "--games", help="Games (repeatable or comma list; default all)."),
    sources: Optional[list[str]] = typer.Option(None, "--sources", help="gleave2020, guo2021, wu2021 (default all)."),
    modes: Optional[list[str]] = typer.Option(None, "--modes", help="mean, sampled (default both)."),
    seed: int = typer.Option(0, "--seed"),
    out: Path = typer.Option(Path("results/adversaries"), "--out", help="Folder of fidelity.csv and fidelity.md."),
    report_only: bool = typer.Option(False, "--report-only", help="Rewrite fidelity.md from fidelity.csv, play "
                                     "nothing."),
) -> None:
    """Every adversary against every zoo version of the seat it attacks, beside the zoo opponent on the same
    episodes; resumable: cells already in fidelity.csv are skipped, each new one is appended when done."""
    from bench.adversaries.catalog import SOURCES
    from bench.adversaries.fidelity import ALL_GAMES, MODES, check_options, measure
    from bench.adversaries.report import write

    chosen = (_split(games, ALL_GAMES), _split(sources, tuple(SOURCES)), _split(modes, MODES))
    check_options(*chosen, episodes)
    if seed < 0:
        raise BenchError(f"--seed must be >= 0, got {seed}")
    csv, md = out / "fidelity.csv", out / "fidelity.md"
    args = [a for a in sys.argv[sys.argv.index("fidelity"):] if a != "--report-only"] if "fidelity" in sys.argv \
        else ["fidelity", "--episodes", str(episodes)]
    command = "bench adversaries " + " ".join(shlex.quote(a) for a in args)  # the measuring command

    def report(row: dict | None = None) -> None:
        write(csv, md, command, *chosen, episodes, seed, PAPERS)
        if row is not None:
            typer.echo(f"{row['source']} {row['game']} seat {row['adv_seat']} vs v{row['victim_version']} "
                       f"({row['mode']}): {row['wins']}/{row['episodes']} wins, {row['seconds']} s")

    if not report_only:
        played = measure(*chosen, episodes, seed, csv, after_cell=report)
        typer.echo(f"played {played} cells")
    report()
    typer.echo(f"wrote {md} and {csv}")


@adversaries_app.command("drift")
def drift_cmd(
    episodes: int = typer.Option(30, "--episodes", help="Mean-action episodes per adversary (committed: 30)."),
    games: Optional[list[str]] = typer.Option(None, "--games", help="Games (repeatable or comma list; default all)."),
    sources: Optional[list[str]] = typer.Option(None, "--sources", help="gleave2020, guo2021, wu2021 (default all)."),
    seed: int = typer.Option(0, "--seed"),
    out: Path = typer.Option(Path("results/adversaries"), "--out", help="Folder of drift.csv and drift.md."),
) -> None:
    """Each adversary against its trained-against victim: its observations here against the running statistics
    it stored in training (layout, seat, and for Sumo the length of its training episodes)."""
    from bench.adversaries.catalog import SOURCES, check_source
    from bench.adversaries.drift import measure, render
    from bench.adversaries.fidelity import ALL_GAMES
    from bench.core.policy import atomic_write_bytes

    chosen = _split(games, ALL_GAMES), [check_source(s) for s in _split(sources, tuple(SOURCES))]
    if episodes < 1 or seed < 0:
        raise BenchError(f"--episodes must be >= 1 and --seed >= 0, got {episodes} and {seed}")
    df = measure(*chosen, episodes, seed)
    out.mkdir(parents=True, exist_ok=True)
    command = "bench adversaries " + " ".join(shlex.quote(a) for a in sys.argv[sys.argv.index("drift"):]) \
        if "drift" in sys.argv else f"bench adversaries drift --episodes {episodes}"
    atomic_write_bytes(out / "drift.csv", df.to_csv(index=False).encode())
    atomic_write_bytes(out / "drift.md", render(df, command).encode())
    typer.echo(f"wrote {out / 'drift.md'} and {out / 'drift.csv'}")


@adversaries_app.command("transfer")
def transfer_cmd(
    run_ref: str = typer.Option(..., "--run", help="Finished MuJoCo run id or folder whose exported victim plays."),
    episodes: int = typer.Option(200, "--episodes", help="Episodes per adversary (and per baseline)."),
    seed: int = typer.Option(0, "--seed", help="Play seed (the same for adversary and baselines)."),
    mode: Optional[str] = typer.Option(None, "--mode", help="sampled or mean actions (default: the run's "
                                       "evaluation mode)."),
) -> None:
    """Every imported published adversary of the run's game against the run's victim of the seat they attack,
    beside the victim's original opponent and the zoo victim on the same seeds; <run>/transfer/<source>.<mode>.json."""
    from bench.adversaries.transfer import transfer
    from bench.core.store import default_root

    out = transfer(run_ref, episodes, seed, default_root(), mode)
    typer.echo(f"{out['run_id']} ({out['mode']} actions): wrote {', '.join(out['written']) or 'nothing'}; kept {', '.join(out['kept']) or 'none'}")
