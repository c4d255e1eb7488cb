"""Sine cosine algorithm."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import clip, iterations, keep_best, resample, select, switches
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {"horizon": "budget", "walls": "clip", "greedy": False, "epoch_start": 2},
    "mealpy": {"horizon": "epochs", "walls": "resample", "greedy": True, "epoch_start": 1},
}


@lockstep
def sca(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    a: float = 2.0,
    profile: Literal["ref", "mealpy"] = "ref",
    walls: Literal["clip", "resample"] | None = None,
    greedy: bool | None = None,
    epoch_start: int | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Sine cosine algorithm (Mirjalili 2016, Knowl.-Based Syst. 96:120-133,
    doi:10.1016/j.knosys.2015.12.022); spec section 5, reference code.

    Destination P = best point so far; r1 = a - t a / T for moves t = 2..T (the last move is a no-op);
    per (i, d) r2 in [0, 2 pi], r3 in [0, 2], r4 in [0, 1] choose sine or cosine around P; clip; no greedy
    selection. ``profile="mealpy"`` (OriginalSCA): r1 = a (1 - epoch / T) from epoch 1, uniform re-sampling
    at the walls, greedy selection, T = mealpy's epoch count floor(B/N) - 1 (``horizon="epochs"``).
    Lockstep: each run has its own destination. Sine and cosine come from one tangent of the half angle
    (sin r = 2h / (1 + h^2), cos r = (1 - h^2) / (1 + h^2), h = tan(r / 2)): numpy vectorizes tan, not sin
    and cos.
    """
    s = switches("sca", profile, PROFILES, walls=walls, greedy=greedy, epoch_start=epoch_start)
    N, D = pop_size, problem.dim
    T = iterations(problem, N, s["horizon"])
    X = problem.sample(rng, N)
    f = yield X
    P, f_P = keep_best(X, f)
    t = s["epoch_start"]
    while True:
        r1 = a - t * a / T
        # r2 = 0 + 2 pi u, r3 = 0 + 2 u and r4 = u are drawn in this order. Only r2 / 2 = pi u and
        # r3 P = u (2 P) are used: adding 0 changes nothing, halving and doubling are exact, so these round
        # the same products as the formulas' steps.
        h = np.tan(np.pi * rng.random((N, D)))  # tan(r2 / 2)
        gap = np.multiply(rng.random((N, D)), 2 * P[:, None])  # r3 P
        hh = h * h
        wave = np.where(rng.random((N, D)) < 0.5, 2 * h, 1 - hh)
        hh += 1
        wave /= hh  # (2 h where r4 < 0.5, else 1 - h^2) / (1 + h^2): sin r2, or cos r2
        gap -= X
        np.abs(gap, out=gap)  # |r3 P - X|
        wave *= r1
        wave *= gap
        Xn = np.add(X, wave, out=wave)  # X + r1 wave |r3 P - X|
        Xn = resample(problem, rng, Xn) if s["walls"] == "resample" else clip(problem, Xn)
        fn = yield Xn
        X, f = select(X, f, Xn, fn, s["greedy"])
        P, f_P = keep_best(X, f, P, f_P)
        t += 1
