"""What the commands print: the console, progress bars, a training run's cost summary, the table of an attack's
seeds, and the progress and summary of cross-play. The work itself is in the layers below."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from bench.core.errors import BenchError
from bench.core.exec.executors import make_executor

console = Console()

SEED_COLUMNS = ("samples", "attacker_win", "victim_win", "tie", "baseline_win", "attacker_payoff", "exploitability",
                "achieved_gap")
"""The summary fields the --seeds table shows (all of them are in each attack's summary.json)."""


def progress_bar() -> Progress:
    """The bar every long command shows: description, bar, done of total, elapsed time."""
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    console=console, transient=False)


def print_summary(rid: str, s: dict) -> None:
    """A finished training run: where it converged (or why there is no test), its total costs, its outputs."""
    final = s["final"]
    console.print(f"run {rid}")
    if "in_tol" not in final:
        console.print(f"ran {s['iterations']} iterations (this game has no reference point, so no convergence test)")
    elif s["converged"]:
        c = s["to_convergence"]
        console.print(f"converged at iteration {s['converged_at']} ({c['iterations']} iterations): "
                      f"{c['updates']} policy updates, {c['train_samples']} train + {c['eval_samples']} eval samples, "
                      f"{c['wall_s']:.2f} s")
    else:
        console.print(f"did not converge in {s['iterations']} iterations (criterion: within "
                      f"{s['criterion']['tol']:.0%} of the half-width for {s['criterion']['patience']} iterations)")
    console.print(f"total: {s['iterations']} iterations, {final['updates']} updates, {final['train_samples']} train + "
                  f"{final['eval_samples']} eval samples, {final['wall_s']:.2f} s")
    if "gap_x" in final:
        console.print(f"output: x = {final['out_0_action']:.4f} (gap_x {final['gap_x']:.4g}), "
                      f"y = {final['out_1_action']:.4f} (gap_y {final['gap_y']:.4g})")


def run_attack_seeds(jobs: list[tuple], executor_name: str, workers: int) -> None:
    """Several attack seeds as jobs over an executor: a progress bar as they finish, a table, the failures."""
    from bench.jobs.attack import attack_job
    from bench.jobs.mapping import run_jobs

    with progress_bar() as progress, make_executor(executor_name, workers) as executor:
        task = progress.add_task(f"{jobs[0][1]} attacks", total=len(jobs))
        report = run_jobs(executor, attack_job, jobs, lambda out, job: progress.advance(task))
    console.print(seed_table([job[2].seed for job in jobs], report.results))
    for err in report.errors:
        console.print(f"[red]failed:[/red] {err}")
    if report.errors:
        raise BenchError(f"{len(report.errors)} of {len(jobs)} attack seeds failed (finished ones are kept)")


def seed_table(seeds: Sequence[int], results: dict[int, dict]) -> Table:
    """One row per finished seed (``results`` by job index), the ``SEED_COLUMNS`` that any of them has."""
    keys = [k for k in SEED_COLUMNS if any(isinstance(s.get(k), (int, float)) for s in results.values())]
    table = Table("seed", *keys)
    for index, summary in sorted(results.items()):
        table.add_row(str(seeds[index]), *(f"{summary[k]:.4g}" if k in summary else "" for k in keys))
    return table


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
