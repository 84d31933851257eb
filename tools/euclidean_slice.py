"""CPU seconds of start-up and of a short Euclidean training slice, in one process (``results/perf/euclidean_amd.md``).

Usage: ``BENCH_RESULTS=/tmp/slice python tools/euclidean_slice.py [SEED]``. Start-up is ``import bench.cli.app``;
the slice is ``bench run --game euclidean_5 --defense mmfatrol --preset small --set max_iterations=40``. CPU
seconds (``time.process_time``), not wall time, so a shared machine's load moves the figure less; run each
variant of the environment (BLAS threads, OpenBLAS core type, bytecode caching) in turn, several rounds.
"""
from __future__ import annotations

import runpy
import sys
import time


def main(seed: str) -> None:
    c0, w0 = time.process_time(), time.perf_counter()
    import bench.cli.app  # noqa: F401 - the start-up being timed

    c1, w1 = time.process_time(), time.perf_counter()
    sys.argv = ["bench", "run", "--game", "euclidean_5", "--defense", "mmfatrol", "--preset", "small",
                "--set", "max_iterations=40", "--seed", seed]
    try:
        runpy.run_module("bench.cli", run_name="__main__")
    except SystemExit:
        pass
    c2, w2 = time.process_time(), time.perf_counter()
    print(f"RESULT import_cpu={c1 - c0:.2f} train_cpu={c2 - c1:.2f} import_wall={w1 - w0:.2f} "
          f"train_wall={w2 - w1:.2f}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "0")
