"""Print the summary table of ``results/adversaries/README.md`` from ``fidelity.csv``.

Why: the README's headline table (each adversary against the victim version it was trained against, in every
seat it is measured in, both action modes, beside the zoo opponent on the same seeds) is copied by hand
otherwise, and hand-copied numbers drift from their CSV. This prints it from the same pairing as
``fidelity.md`` (``bench.adversaries.report.paired``).

Usage: ``python tools/fidelity_summary.py [results/adversaries/fidelity.csv] [--nonloss]`` (``--nonloss``: the
non-loss rate, wins + ties, the report's second criterion, instead of the win rate).
"""
from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from bench.adversaries.catalog import SOURCES, game_entry
from bench.adversaries.report import load, paired


def cell(rate: float, low: float, high: float, diff: float | None = None, marked: bool = False) -> str:
    if pd.isna(rate):
        return "not run"
    text = f"{100 * rate:.1f}% [{100 * low:.1f}, {100 * high:.1f}]"
    return text + ("" if diff is None else f" ({diff:+.1f})") + (" †" if marked else "")


def summary(csv: Path, nonloss: bool = False) -> list[str]:
    pairs = paired(load(csv))
    head = ["| game | adversary seat | victim (zoo) | actions | zoo opponent | "
            + " | ".join(SOURCES) + " |", "|---|---|---|---|---|" + "---|" * len(SOURCES)]
    lines = []
    for (game, seat, version, mode), group in pairs.groupby(["game", "adv_seat", "victim_version", "mode"]):
        if version != game_entry(str(game)).victim_version:
            continue
        by = group.set_index("source")
        first = group.iloc[0]
        rate, low, high, diff = (("nonloss", "nonloss_low", "nonloss_high", "nonloss_diff_points") if nonloss
                                 else ("win_rate", "ci_low", "ci_high", "diff_points"))
        base = ("base_nonloss", "base_nonloss_low", "base_nonloss_high") if nonloss else \
            ("base_win_rate", "base_ci_low", "base_ci_high")
        row = [str(game), str(seat), f"v{version}", str(mode), cell(*(first[c] for c in base))]
        row += [cell(by.at[s, rate], by.at[s, low], by.at[s, high], by.at[s, diff], not by.at[s, "same_machine"])
                if s in by.index else "not run" for s in SOURCES]
        lines.append("| " + " | ".join(row) + " |")
    return head + lines


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--nonloss"]
    path = Path(args[0] if args else "results/adversaries/fidelity.csv")
    print("\n".join(summary(path, nonloss="--nonloss" in sys.argv[1:])))
