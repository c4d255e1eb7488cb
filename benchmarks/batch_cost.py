"""The harness's cost per batch: in-run cost per evaluation at ``pop_size = 1`` against the problem's own
per-call cost, in one run, in turns.

Run with ``.venv/bin/python benchmarks/batch_cost.py [--reps N]``. An optimizer that evaluates one point at
a time (scipy's Nelder-Mead, an ask/tell library asking for one point) pays the harness's per-batch work on
every evaluation. Measured here: ``random-search`` with ``pop_size = 1`` through ``harness.run_once`` (its
own draw, the generator hand-over, the evaluator's checks and records), divided by its evaluations, beside
a loop calling ``problem.evaluate`` on one point, on CEC 2017 F5 at D = 10 and the classic sphere at
D = 10. Targets (issue 16): at most 1.3x the problem's own cost on F5, at most 2x on the sphere. "added us"
is what a batch costs beyond the problem's own call (the draw, the hand-over, the checks and records).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from harness import get_problem, run_once

CASES = (("cec2017-f5", 1.3), ("classic-sphere", 2.0))
EVALUATIONS = 20_000


def own(problem, points: np.ndarray) -> float:
    """Microseconds per call of ``problem.evaluate`` on one point."""
    t = time.perf_counter()
    for x in points:
        problem.evaluate(x)
    return (time.perf_counter() - t) / len(points) * 1e6


def in_run(problem, seed: int) -> float:
    """Microseconds per evaluation of a whole run of random search, one point a batch."""
    t = time.perf_counter()
    result = run_once("random-search", problem, EVALUATIONS, seed, pop_size=1)
    return (time.perf_counter() - t) / result.evaluations * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=7, help="turns (default 7)")
    reps = parser.parse_args().reps
    print(f"{'problem':<16} {'own us':>8} {'in-run us':>10} {'added us':>9} {'ratio':>6} {'target':>7}")
    for name, target in CASES:
        problem = get_problem(name, 10)
        points = np.random.default_rng(0).uniform(problem.lower, problem.upper, (EVALUATIONS, 1, 10))
        own(problem, points[:1000]), in_run(problem, 0)  # warm-up
        a, b = [], []
        for rep in range(reps):
            a.append(own(problem, points))
            b.append(in_run(problem, rep + 1))
        own_us, run_us = np.median(a), np.median(b)
        ratio, added = run_us / own_us, run_us - own_us
        met = "met" if ratio <= target else "missed"
        print(f"{name:<16} {own_us:8.2f} {run_us:10.2f} {added:9.2f} {ratio:6.2f} {target:7.1f} {met}")


if __name__ == "__main__":
    main()
