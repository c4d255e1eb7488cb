"""Throughput of the same mid-size sweep on the process pool and on a local Dask cluster.

Run with ``.venv/bin/python benchmarks/dask_throughput.py [WORKERS] [ROUNDS]``. Both executors get the
same worker count and the same 640 runs, through the path a sweep takes (Dask in batches of runs); the time
to start the workers is reported apart from the throughput of the runs themselves (each executor first runs
one warm-up run per worker, so imports are not counted either). Rounds alternate the two executors so that
a slow spell of the machine falls on both, and their medians are compared. Target (issue 8): Dask at least
90% of the pool.
"""

from __future__ import annotations

import statistics
import sys
import time

from harness import spec
from harness.executors import executor
from harness.runner import run_one

SPEC = """
name = "throughput"
runs = 40
master_seed = 5
budget = 10000
dims = [10]
problems = ["cec2017-f1", "cec2017-f5", "cec2017-f12", "cec2017-f22"]
optimizers = ["de", "pso", "sma", "slsma"]
"""


def measure(kind: str, keys: list, workers: int) -> tuple[float, float]:
    """(seconds to start the workers, runs per second once started), through the sweep's own path."""

    def died(key, reason):
        raise RuntimeError(f"{key.digest}: {reason}")

    t = time.perf_counter()
    with executor(kind, workers) as pool:
        for _ in pool.results(run_one, keys[:1] * workers, died):
            pass
        startup = time.perf_counter() - t
        t = time.perf_counter()
        n = sum(1 for _ in pool.results(run_one, keys, died))
        rate = n / (time.perf_counter() - t)
    return startup, rate


def main() -> None:
    workers = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    keys = spec.parse(SPEC).plan()
    print(f"{len(keys)} runs (4 optimizers x 4 CEC 2017 functions at D = 10 x 40 runs, 10,000 evaluations), "
          f"{workers} workers, {rounds} rounds alternating the executors")  # fmt: skip
    rates: dict[str, list[float]] = {"process": [], "dask": []}
    for r in range(rounds):
        for kind in rates:
            startup, rate = measure(kind, keys, workers)
            rates[kind].append(rate)
            print(f"round {r + 1} {kind:>8}: start {startup:5.1f} s, then {rate:6.2f} runs/s")
    median = {kind: statistics.median(v) for kind, v in rates.items()}
    print(f"median: process {median['process']:.2f} runs/s, dask {median['dask']:.2f} runs/s")
    print(f"Dask / process pool throughput: {median['dask'] / median['process']:.1%} (target >= 90%)")


if __name__ == "__main__":
    main()
