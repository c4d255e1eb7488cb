"""Whale optimization algorithm."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import choice, clip, iterations, keep_best, rows, select, switches, uniform
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {
        "horizon": "budget",
        "rand_whale": "per_dimension",
        "l_range": "code",
        "shared_r": False,
        "greedy": False,
        "epoch_start": 0,
    },
    "mealpy": {
        "horizon": "epochs",
        "rand_whale": "uniform",
        "l_range": "paper",
        "shared_r": True,
        "greedy": True,
        "epoch_start": 1,
    },
}


@lockstep
def woa(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    b: float = 1.0,
    profile: Literal["ref", "mealpy"] = "ref",
    rand_whale: Literal["per_dimension", "per_individual", "uniform"] | None = None,
    l_range: Literal["code", "paper"] | None = None,
    shared_r: bool | None = None,
    greedy: bool | None = None,
    epoch_start: int | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Whale optimization algorithm (Mirjalili & Lewis 2016, Adv. Eng. Softw. 95:51-67,
    doi:10.1016/j.advengsoft.2016.01.008); spec section 4, reference code.

    a: 2 -> 0 and a2: -1 -> -2 linearly; per whale scalars A = 2 a r1 - a, C = 2 r2, l = (a2 - 1) u + 1 in
    [a2, 1] (``l_range="paper"``: U(-1, 1)) and p. p < 0.5 and |A| >= 1: search around a random whale drawn
    anew for every coordinate (WOA-1; ``rand_whale="per_individual"``, or ``"uniform"`` for mealpy's fresh
    random point); p < 0.5 and |A| < 1: encircle the leader; p >= 0.5: spiral. Moves use one snapshot of the
    population (0.4). ``profile="mealpy"`` (OriginalWOA): C and A share r, l in [-1, 1], a fresh random point,
    greedy selection, epochs counted from 1, schedules over mealpy's epoch count floor(B/N) - 1
    (``horizon="epochs"``). Lockstep: each run has its own leader.
    """
    s = switches(
        "woa", profile, PROFILES, rand_whale=rand_whale, l_range=l_range, shared_r=shared_r,
        greedy=greedy, epoch_start=epoch_start,
    )  # fmt: skip
    choice("woa", "rand_whale", s["rand_whale"], ("per_dimension", "per_individual", "uniform"))
    choice("woa", "l_range", s["l_range"], ("code", "paper"))
    N, D = pop_size, problem.dim
    T = iterations(problem, N, s["horizon"])
    X = problem.sample(rng, N)
    # Entry (r, j, d) of the runs' populations is at j D + columns[r, 0, d] of their flat array: the random
    # whale per coordinate is one flat ``take`` (several times cheaper than ``take_along_axis``).
    columns = np.arange(problem.runs)[:, None, None] * (N * D) + np.arange(D)
    f = yield X
    best, f_best = keep_best(X, f)
    t = 0
    while True:
        tau = (t + s["epoch_start"]) / T
        a, a2 = 2.0 - 2.0 * tau, -1.0 - tau
        r1, r2, u, p = np.moveaxis(rng.random((4, N, 1)), 1, 0)
        A = 2 * a * r1 - a
        C = 2 * (r1 if s["shared_r"] else r2)
        l = (a2 - 1) * u + 1 if s["l_range"] == "code" else 2 * u - 1
        if s["rand_whale"] == "per_dimension":
            at = rng.integers(N, size=(N, D))
            at *= D
            at += columns
            target = X.take(at)
        elif s["rand_whale"] == "per_individual":
            target = rows(X, rng.integers(N, size=N))
        else:
            target = uniform(problem, rng, (N, D))
        # |A| >= 1: search around the random whale; |A| < 1: encircle the leader (the same move); p >= 0.5:
        # the spiral |leader - X| e^(b l) cos(2 pi l) + leader, computed as that move around the leader
        # with C = 1 and A = e^(b l) (-cos(2 pi l)) in two factors: leader - |1 leader - X| e^(b l) (-cos)
        # has the same bits (1 x, x 1 and -x are exact, and x - (-y) is x + y), and each whale makes one move.
        leader = best[:, None]
        spiral = p >= 0.5
        np.copyto(target, leader, where=spiral | (np.abs(A) < 1))
        Xn = np.multiply(np.where(spiral, 1.0, C), target)  # Xn = target - A |C target - X|, in place
        Xn -= X
        np.abs(Xn, out=Xn)
        Xn *= np.where(spiral, np.exp(b * l), A)
        Xn *= np.where(spiral, -np.cos(2 * np.pi * l), 1.0)
        np.subtract(target, Xn, out=Xn)
        Xn = clip(problem, Xn)
        fn = yield Xn
        X, f = select(X, f, Xn, fn, s["greedy"])
        best, f_best = keep_best(X, f, best, f_best)
        t += 1
