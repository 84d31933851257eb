"""Learning check that can fail: does the defenses' own MuJoCo learner learn, and do broken learners fail it?

The check itself is ``bench.evaluate.learning`` (cases, arms, verdicts); this script runs it from the command
line and records the command and commit. Usage (``--help`` for all options):

    PYTHONPATH=$PWD python tools/learning_check.py --seeds 0 1 2 --out results/learning_checks/broken_learner
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from bench.evaluate.learning import ARMS, CASES, calibrate, run_arm, write
from bench.machine import revision_line


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", nargs="+", default=["sumo_ants_fresh_mlp", "sumo_ants_zoo_lstm"],
                        choices=list(CASES))
    parser.add_argument("--arms", nargs="+", default=list(ARMS), choices=list(ARMS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--updates", type=int, help="PPO updates of 4 x 512 env steps (default: the case's budget)")
    parser.add_argument("--eval-every", type=int, default=16)
    parser.add_argument("--episodes", type=int, default=200, help="evaluation episodes per row")
    parser.add_argument("--calibrate", nargs="+", type=float, metavar="THRESHOLD",
                        help="only print the start's win rate at these thresholds (first seed)")
    parser.add_argument("--out", type=Path, help="output prefix: writes <out>.csv and <out>.md")
    args = parser.parse_args(argv)
    if min(args.eval_every, args.episodes) < 1 or (args.updates is not None and args.updates < 1):
        parser.error("--updates, --eval-every and --episodes must be >= 1")
    if args.calibrate:
        for name in args.cases:
            calibrate(name, args.calibrate, args.seeds[0], args.episodes)
        return 0
    if args.out is None:
        parser.error("--out is required (unless --calibrate)")
    version, command = f"`{revision_line()}`", " ".join(["python", "tools/learning_check.py", *sys.argv[1:]])
    rows: list[dict[str, Any]] = []
    planned = len(args.cases) * len(args.seeds) * len(args.arms)
    for name in args.cases:  # seed by seed, all arms of a seed together; files rewritten after every arm
        for seed in args.seeds:
            for arm in args.arms:
                rows += run_arm(name, arm, seed, args.updates or CASES[name].updates, args.eval_every,
                                args.episodes)
                done = f"{len({(r['case'], r['seed'], r['arm']) for r in rows})} of {planned}"
                text = write(pd.DataFrame(rows), args.out, command, f"{version}; runs done: {done}")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
