"""CEC 2017 evaluation speed at D = 30: ours (batches of 30 and 1000) against opfunu (one vector per call).

Run with ``.venv/bin/python benchmarks/cec2017_speed.py``. Every timing is the best of several repeats, all
measured in this run, on F1 and F3..F30. Targets (issue 3): median speed-up over opfunu >= 30x at batch 30,
median <= 1.5 us per evaluation at batch 1000 (the organizers' C code takes about 2.1 us).
"""

from __future__ import annotations

import time

import numpy as np
import opfunu

from problems.cec2017 import CEC2017, SUITE

DIM = 30


def per_eval(fn, X: np.ndarray, batch: int, seconds: float = 0.15, repeats: int = 5) -> float:
    """Best-of-``repeats`` microseconds per evaluation of ``fn`` on ``batch`` rows at a time."""
    fn(X[:batch])
    calls = max(1, int(seconds / max(_once(fn, X[:batch]), 1e-7)))
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(calls):
            fn(X[:batch])
        best = min(best, (time.perf_counter() - t) / calls)
    return best / batch * 1e6


def _once(fn, X) -> float:
    t = time.perf_counter()
    fn(X)
    return time.perf_counter() - t


def opfunu_problem(number: int):
    """opfunu's class for official F``number`` (opfunu renumbers: F1 -> F12017, F3..F30 -> F2..F29)."""
    k = 1 if number == 1 else number - 1
    return getattr(opfunu.cec_based.cec2017, f"F{k}2017")(ndim=DIM)


def main() -> None:
    rng = np.random.default_rng(2017)
    X = rng.uniform(-100, 100, (1000, DIM))
    rows = []
    print(f"CEC 2017, D = {DIM}, microseconds per evaluation (best of 5 repeats)")
    print(f"{'F':>4} {'ours b30':>9} {'ours b1000':>11} {'opfunu':>8} {'x b30':>7} {'x b1000':>8}")
    for n in SUITE:
        ours = CEC2017(n, DIM)
        op = opfunu_problem(n)

        def one_by_one(batch, op=op):
            for x in batch:
                op.evaluate(x)

        b30 = per_eval(ours.evaluate, X, 30)
        b1000 = per_eval(ours.evaluate, X, 1000)
        ref = per_eval(one_by_one, X, 30)
        rows.append((n, b30, b1000, ref))
        print(f"{n:>4} {b30:9.2f} {b1000:11.2f} {ref:8.1f} {ref / b30:7.1f} {ref / b1000:8.1f}")
    a = np.array(rows)
    print(
        f"{'med':>4} {np.median(a[:, 1]):9.2f} {np.median(a[:, 2]):11.2f} {np.median(a[:, 3]):8.1f} "
        f"{np.median(a[:, 3] / a[:, 1]):7.1f} {np.median(a[:, 3] / a[:, 2]):8.1f}"
    )
    print(
        f"median speed-up over opfunu at batch 30: {np.median(a[:, 3] / a[:, 1]):.1f}x (target >= 30x); "
        f"median at batch 1000: {np.median(a[:, 2]):.2f} us/eval (target <= 1.5)"
    )
    floors(X[:30], dict(zip(a[:, 0].astype(int), a[:, 3], strict=True)))


def floors(X: np.ndarray, opfunu_us: dict[int, float]) -> None:
    """What no numpy formulation of F1 and F5 can avoid at batch 30, beside opfunu's cost of one vector."""
    f1, f5 = CEC2017(1, DIM), CEC2017(5, DIM)
    o, T = f1.shifts[0], f1._T
    Z = (X - f5.shifts[0]) @ f5._T
    rotate = per_eval(lambda x: (x - o) @ T, X, 30) * 30
    cosines = per_eval(lambda x: np.cos(2.0 * np.pi * Z), X, 30) * 30
    print(
        f"floors at batch 30 (us per call of 30 rows): F1's shift and rotation alone {rotate:.1f} "
        f"(opfunu's whole F1: {opfunu_us[1]:.1f} per vector); F5's 900 cosines alone {cosines:.1f} "
        f"(opfunu's whole F5: {opfunu_us[5]:.1f}; F5 can be at most {opfunu_us[5] * 30 / cosines:.0f}x)"
    )


if __name__ == "__main__":
    main()
