"""What the commands print: the console, progress bars, a training run's cost summary and the table of an
attack's seeds. Only display: the commands run their jobs (``bench.cli.attack``, ``bench.cli.play``)."""
from __future__ import annotations

from typing import Sequence

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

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


def seed_table(seeds: Sequence[int], results: dict[int, dict]) -> Table:
    """One row per finished seed (``results`` by job index), the ``SEED_COLUMNS`` that any of them has."""
    keys = [k for k in SEED_COLUMNS if any(isinstance(s.get(k), (int, float)) for s in results.values())]
    table = Table("seed", *keys)
    for index, summary in sorted(results.items()):
        table.add_row(str(seeds[index]), *(f"{summary[k]:.4g}" if k in summary else "" for k in keys))
    return table
