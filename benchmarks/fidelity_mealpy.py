"""Fidelity and overhead of our seven baselines (mealpy profile) against mealpy 3.0.3.

mealpy 3.0.3 pins numpy <= 1.26, so this runs in its own environment::

    make bench        # creates .venv-bench with mealpy 3.0.3 and this package, then runs this script
    .venv-bench/bin/python benchmarks/fidelity_mealpy.py overhead    # one part only (fidelity | overhead)

Part 1: official CEC 2017 F1, F5 and F10 at D = 10, 25 runs each, 10,000 evaluations, population 30: the
medians of the final errors and the two-sided Mann-Whitney p (mealpy with mode="swarm" and
epoch = B // N - 1, as spec section 13 prescribes). Part 2: each optimizer's own overhead per evaluation at
population 30, D = 30, on a problem that costs nothing, beside mealpy's, and the ratio; ours is timed in
the project's own environment (.venv, as ``make install`` builds it, numpy 2) when it exists, mealpy in
the one it requires, both within this run.
"""

from __future__ import annotations

import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from scipy.stats import mannwhitneyu

import harness
from harness import Problem

MEALPY = {  # ours -> (mealpy module, class, constructor arguments)
    "de": ("DE", "OriginalDE", {"wf": 0.5, "cr": 0.5, "strategy": 0}),
    "pso": ("PSO", "OriginalPSO", {"c1": 2.0, "c2": 2.0, "w": 0.4}),
    "gwo": ("GWO", "OriginalGWO", {}),
    "woa": ("WOA", "OriginalWOA", {}),
    "sca": ("SCA", "OriginalSCA", {}),
    "ssa": ("SSO", "OriginalSSO", {}),  # salp swarm: mealpy's SSA is sparrow search
    "sma": ("SMA", "OriginalSMA", {"p_t": 0.03}),
}
FUNCTIONS = (1, 5, 10)
RUNS, BUDGET, POP, DIM = 25, 10_000, 30, 10


def mealpy_run(name: str, objective, lower, upper, budget: int, seed: int) -> tuple[float, int]:
    """One mealpy run; returns its best value and the evaluations it used (it overshoots by an epoch)."""
    import mealpy

    module, cls, kwargs = MEALPY[name]
    calls = [0]

    def counted(x):
        calls[0] += 1
        return objective(x)

    model = getattr(getattr(mealpy, module), cls)(epoch=budget // POP - 1, pop_size=POP, **kwargs)
    problem = {
        "obj_func": counted,
        "bounds": mealpy.FloatVar(lb=lower, ub=upper),
        "minmax": "min",
        "log_to": None,
    }
    best = model.solve(problem, mode="swarm", seed=seed)
    return float(best.target.fitness), calls[0]


def fidelity_cell(args: tuple[str, int]) -> tuple[str, int, np.ndarray, np.ndarray, int]:
    name, number = args
    p = harness.get_problem(f"cec2017-f{number}", DIM)
    ours = np.array([harness.run_once(name, p, BUDGET, seed, profile="mealpy").error for seed in range(RUNS)])
    theirs, used = [], 0
    for seed in range(RUNS):
        value, used = mealpy_run(
            name, lambda x: float(p.evaluate(x[None])[0]), p.lower, p.upper, BUDGET, seed
        )
        theirs.append(max(value - p.f_opt, 0.0) if value - p.f_opt >= 1e-8 else 0.0)
    return name, number, ours, np.array(theirs), used


class Free(Problem):
    """A problem that costs (almost) nothing, so that only the optimizer's own work is timed."""

    def __init__(self) -> None:
        super().__init__("free", 30, -100.0, 100.0, 0.0)

    def _evaluate(self, X):
        return np.ones(len(X))


def ours_overhead(name: str, budget: int = 30_000) -> float:
    """Our microseconds per evaluation on the free problem (the whole harness path), best of 3 after a
    warm-up run, so that imports and first calls are not counted."""
    free = Free()
    harness.run_once(name, free, 3_000, 0, profile="mealpy")
    best = np.inf
    for seed in range(3):
        t = time.perf_counter()
        harness.run_once(name, free, budget, seed, profile="mealpy")
        best = min(best, (time.perf_counter() - t) / budget * 1e6)
    return best


def mealpy_overhead(name: str, budget: int = 30_000) -> float:
    """mealpy's microseconds per evaluation on the same free problem: one run after a warm-up run (its
    runs are long; ``overheads`` repeats this)."""
    free = Free()
    mealpy_run(name, lambda x: 1.0, free.lower, free.upper, 3_000, 0)
    t = time.perf_counter()
    _, used = mealpy_run(name, lambda x: 1.0, free.lower, free.upper, budget, 0)
    return (time.perf_counter() - t) / used * 1e6


def fidelity() -> None:
    cells = [(name, n) for name in MEALPY for n in FUNCTIONS]
    print(f"Part 1: CEC 2017 (official) at D = {DIM}, {RUNS} runs, {BUDGET} evaluations, population {POP}")
    print(
        f"{'algorithm':<10} {'F':>3} {'median ours':>13} {'median mealpy':>14} {'MW p':>9} {'mealpy FEs':>10}"
    )
    with ProcessPoolExecutor(2) as pool:
        for name, n, ours, theirs, used in pool.map(fidelity_cell, cells):
            same = np.array_equal(ours, theirs)
            p = 1.0 if same else mannwhitneyu(ours, theirs, alternative="two-sided").pvalue
            flag = "  <- differs (p < 0.05)" if p < 0.05 else ""
            medians = f"{np.median(ours):13.4g} {np.median(theirs):14.4g}"
            print(f"{name:<10} {n:>3} {medians} {p:9.3g} {used:>10}{flag}")


def overheads() -> None:
    """Ours timed where the harness runs (the project's .venv, numpy 2) when that exists, else here;
    mealpy here, in the environment it requires (numpy <= 1.26). Each algorithm is timed in three rounds
    that alternate ours and mealpy, and each side's fastest round counts: a slow spell of this (shared)
    machine then falls on both sides and is not taken for the cost of either."""
    home = Path(__file__).resolve().parents[1] / ".venv" / "bin" / "python"

    def ours(name: str) -> tuple[float, str]:
        if not home.exists():
            return ours_overhead(name), np.__version__
        out = subprocess.run([str(home), __file__, "ours-overhead", name], capture_output=True, text=True)
        value, version = out.stdout.split()
        return float(value), version

    print(
        f"Part 2: optimizer overhead per evaluation, population {POP}, D = 30, a problem that costs nothing"
    )
    print(f"{'algorithm':<10} {'ours us':>9} {'mealpy us':>10} {'ratio':>7}")
    for name in MEALPY:
        mine = theirs = np.inf
        for _ in range(3):
            value, version = ours(name)
            mine, theirs = min(mine, value), min(theirs, mealpy_overhead(name))
        print(f"{name:<10} {mine:9.2f} {theirs:10.2f} {theirs / mine:7.1f}x")
    where = home.parent.parent.name if home.exists() else "this environment"
    print(f"(ours in {where} with numpy {version}; mealpy here with numpy {np.__version__})")


def main() -> None:
    if sys.argv[1:2] == ["ours-overhead"]:  # the part run in the project's own environment
        print(ours_overhead(sys.argv[2]), np.__version__)
        return
    try:
        import mealpy  # noqa: F401
    except ImportError:
        sys.exit("mealpy is not installed here: run `make bench` (it uses .venv-bench with mealpy 3.0.3)")
    parts = sys.argv[1:] or ["fidelity", "overhead"]
    if "fidelity" in parts:
        fidelity()
    if "overhead" in parts:
        overheads()


if __name__ == "__main__":
    main()
