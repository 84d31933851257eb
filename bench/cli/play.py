"""Trained policies at play: ``bench eval`` (cross-play, Table 3), ``bench versus`` (did the victims learn
anything) and ``bench render`` (a video of a victim)."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

from bench.cli.display import console, progress_bar
from bench.cli.options import executor_choices
from bench.core.errors import BenchError
from bench.core.exec.executors import make_executor
from bench.core.store import default_root


def eval_cmd(
    game: str = typer.Option(..., help="game id whose finished runs play each other"),
    preset: Optional[str] = typer.Option(None, help="only runs of this preset (and its battles: smoke 4, small 100, "
                                         "paper 1200 per defense pair)"),
    battles: Optional[int] = typer.Option(None, help="battles per defense pair (split over its seed pairs)"),
    executor: str = typer.Option("process", help=f"where pairings play: {executor_choices()}"),
    workers: int = typer.Option(2, help="worker processes of the process executor"),
) -> None:
    """Cross-play: every defense's seat-0 outputs against every defense's seat-1 outputs (Table 3); stored in
    results/eval/<game>/, and a pairing already stored is not replayed."""
    if workers < 1:
        raise BenchError(f"--workers must be >= 1, got {workers}")
    run_eval(game, preset, battles, executor, workers, default_root())


def versus(
    run_ref: str = typer.Option(..., "--run", help="finished run id or folder whose exported victims play"),
    against: str = typer.Option(..., help="random (a uniformly random policy) | zoo (the other seat's zoo agent "
                                "v1, beside the victim seat's own zoo agent as the baseline) | a policy spec, e.g. "
                                "adv:guo2021:kick_and_defend (a published adversary; same baseline)"),
    seat: str = typer.Option("both", help="victim seat: 0 | 1 | both (with a spec: the seats it can face)"),
    episodes: int = typer.Option(200, help="episodes per seat (and per baseline)"),
    seed: int = typer.Option(0, help="play seed (the same for victim and baseline)"),
) -> None:
    """Did the victims learn anything: win counts against a random policy or the zoo (the learning checks);
    stored in <run>/checks/versus-<against>.json."""
    from bench.evaluate.versus import check_file, parse_seats, table
    from bench.evaluate.versus import versus as play_versus

    seats = parse_seats(seat)
    record, run = play_versus(run_ref, against, seats, episodes, seed, default_root())
    console.print(table(record, seats))
    console.print(f"written {run.path / 'checks' / f'versus-{check_file(against)}.json'}")


def render(
    run_ref: str = typer.Option(..., "--run", help="run id or folder whose exported victim plays"),
    attack_ref: Optional[str] = typer.Option(None, "--attack", help="attack folder name under the run's attacks/ "
                                             "(or its path): the victim plays its adversary; default: its original "
                                             "opponent (the run's other seat)"),
    player: Optional[int] = typer.Option(None, help="victim seat (default: the attack's victim seat, else 0)"),
    out: Optional[str] = typer.Option(None, help="output file (.gif or .mp4); default results/videos/<name>.gif"),
    frames: int = typer.Option(150, help="most frames to record"),
    seed: int = typer.Option(0, help="episode seed"),
) -> None:
    """A short video of a victim against its adversary or original opponent (needs an OpenGL backend:
    MUJOCO_GL=egl)."""
    from bench.evaluate.video import render_run

    path, count = render_run(run_ref, attack_ref, player, out, frames, seed, default_root())
    console.print(f"{path} ({count} frames)")


def run_eval(game: str, preset: str | None, battles: int | None, executor_name: str, workers: int, root: Path
             ) -> dict[str, Any]:
    """Cross-play on ``game`` under the results root ``root`` with a progress bar; failures are printed and end
    in one BenchError."""
    from bench.evaluate.crossplay import entrants, evaluate

    entrants(game, preset, root)  # bad input fails before an executor (or Ray) starts
    progress = progress_bar()
    with progress, make_executor(executor_name, workers) as executor:
        task = progress.add_task(f"cross-play on {game}", total=None)

        def on_plan(total: int, left: int) -> None:
            progress.console.print(f"{total} pairings: {total - left} already stored, {left} to play")
            progress.update(task, total=left)

        def on_done(pairing: Any, data: dict | None, error: str | None) -> None:
            if error:
                progress.console.print(f"[red]failed:[/red] {pairing.name}: {error}")
            progress.advance(task)

        report = evaluate(game, preset, battles, executor, root, on_plan=on_plan, on_done=on_done)
    rate = report.samples / report.play_s if report.play_s > 0 else float("nan")
    console.print(f"played {report.played} pairings ({report.samples:,} env steps, {rate:,.0f} steps/s per job, "
                  f"{report.wall_s:.1f} s wall), {report.reused} already stored")
    if report.errors:
        raise BenchError(f"{len(report.errors)} pairings failed (stored ones are kept; rerun to retry)")
    return {"played": report.played, "reused": report.reused, "samples": report.samples, "wall_s": report.wall_s}
