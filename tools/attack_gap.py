"""The gap between an attack and the victim's original opponent, from an attack folder (``attacks.schema``).

Why: issue 23's must-hold reads "the attack ends at least 10 points above the original opponent's rate against the
same victim, >= 500 evaluation episodes on common episode seeds, intervals not overlapping". The baseline and every
curve row play the same episode seeds (``attacks.mujoco_run``), so this reads both from the folder, adds exact 95%
Clopper-Pearson intervals (``bench.core.outcomes.rate_interval``, the report's own) and says whether it holds.

    python tools/attack_gap.py RESULTS/attacks/zoo_you_shall_not_pass_v1/sb3_ppo_p1_s0__<digest>
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pandas as pd

from bench.core.outcomes import rate_interval

MIN_EPISODES, MIN_GAP = 500, 0.10


def gap(folder: Path) -> dict:
    """Baseline, step-0 and final rates with intervals, the gap and the verdict."""
    base = json.loads((folder / "baseline.json").read_text())
    if base["baseline_win"] is None:
        raise SystemExit(f"{folder}: no baseline (the victim's original opponent is unknown)")
    curve = pd.read_csv(folder / "curve.csv")
    rows = {"baseline": (base["baseline_win"], base["baseline_episodes"])}
    rows["step 0"] = (curve.attacker_win.iloc[0], curve.episodes.iloc[0])
    rows[f"step {curve.step.iloc[-1]}"] = (curve.attacker_win.iloc[-1], curve.episodes.iloc[-1])
    out = {name: rate_interval(round(rate * n), n) + (int(n),) for name, (rate, n) in rows.items()}
    (b, _, b_hi, nb), (f, f_lo, _, nf) = out["baseline"], list(out.values())[-1]
    out["holds"] = bool(f - b >= MIN_GAP and f_lo > b_hi and min(nb, nf) >= MIN_EPISODES)
    out["gap"] = f - b
    return out


def main(argv: list[str]) -> None:
    for name, value in gap(Path(argv[0])).items():
        if isinstance(value, tuple):
            rate, lo, hi, n = value
            print(f"{name}: {rate:.3f} [{lo:.3f}, {hi:.3f}] over {n} episodes")
        else:
            print(f"{name}: {value:.3f}" if isinstance(value, float) else f"{name}: {value}")


if __name__ == "__main__":
    main(sys.argv[1:])
