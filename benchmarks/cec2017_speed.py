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


def per_eval(timers: dict[str, tuple], seconds: float = 0.1, repeats: int = 5) -> dict[str, float]:
    """Best-of-``repeats`` microseconds per evaluation for each ``name: (fn, rows)``.

    The timers take turns within every repeat, so a drift of the machine's speed (this is a shared VM)
    affects all of them alike instead of favouring whichever ran in the faster moment.
    """
    calls = {}
    for name, (fn, rows) in timers.items():
        fn(rows)
        t = time.perf_counter()
        fn(rows)
        calls[name] = max(1, int(seconds / max(time.perf_counter() - t, 1e-7)))
    best = dict.fromkeys(timers, np.inf)
    for _ in range(repeats):
        for name, (fn, rows) in timers.items():
            t = time.perf_counter()
            for _ in range(calls[name]):
                fn(rows)
            best[name] = min(best[name], (time.perf_counter() - t) / calls[name] / len(rows) * 1e6)
    return best


def opfunu_problem(number: int):
    """opfunu's class for official F``number`` (opfunu renumbers: F1 -> F12017, F3..F30 -> F2..F29)."""
    k = 1 if number == 1 else number - 1
    return getattr(opfunu.cec_based.cec2017, f"F{k}2017")(ndim=DIM)


def main() -> None:
    rng = np.random.default_rng(2017)
    X = rng.uniform(-100, 100, (1000, DIM))
    rows = []
    print(f"CEC 2017, D = {DIM}, microseconds per evaluation (best of 5 interleaved repeats)")
    print(f"{'F':>4} {'ours b30':>9} {'ours b1000':>11} {'opfunu':>8} {'x b30':>7} {'x b1000':>8}")
    for n in SUITE:
        ours = CEC2017(n, DIM)
        op = opfunu_problem(n)

        def one_by_one(batch, op=op):
            for x in batch:
                op.evaluate(x)

        t = per_eval(
            {"b30": (ours.evaluate, X[:30]), "b1000": (ours.evaluate, X), "ref": (one_by_one, X[:30])}
        )
        b30, b1000, ref = t["b30"], t["b1000"], t["ref"]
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


if __name__ == "__main__":
    main()
