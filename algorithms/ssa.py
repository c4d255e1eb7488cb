"""Salp swarm algorithm (not the sparrow search algorithm that mealpy calls SSA)."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import clip, iterations, keep_best, rows, select, switches
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {
        "horizon": "budget",
        "half": "floor",
        "sort": False,
        "greedy": False,
        "chain": "sequential",
        "epoch_start": 2,
    },
    "mealpy": {
        "horizon": "epochs",
        "half": "ceil",
        "sort": True,
        "greedy": True,
        "chain": "snapshot",
        "epoch_start": 1,
    },
}


@lockstep
def ssa(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    n_leaders: int = 0,
    profile: Literal["ref", "mealpy"] = "ref",
    sort: bool | None = None,
    greedy: bool | None = None,
    chain: Literal["sequential", "snapshot"] | None = None,
    epoch_start: int | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Salp swarm algorithm (Mirjalili et al. 2017, Adv. Eng. Softw. 114:163-191,
    doi:10.1016/j.advengsoft.2017.07.002); spec section 6, reference code.

    c1 = 2 exp(-(4 l / L)^2) for moves l = 2..L; the first floor(N/2) salps lead (``n_leaders`` = 0; 1 is the
    paper's single leader): F +- c1 ((ub - lb) c2 + lb) with c3 < 0.5 choosing the sign, per (i, d); the
    followers average with their predecessor in index order, the predecessor already moved (a short loop over
    rows: the chain is the algorithm; the snapshot chain below is one vectorized step). Food source
    F = best so far; clip; no greedy selection.
    ``profile="mealpy"`` (SSO.OriginalSSO): population sorted by fitness each epoch, followers read the
    pre-move predecessor (swarm mode), greedy selection, epochs counted from 1, ceil(N/2) leaders (``half``),
    and schedules over mealpy's epoch count floor(B/N) - 1 (``horizon="epochs"``). Lockstep: each run has
    its own food source; the chain's loop over rows serves every run at once.
    """
    s = switches(
        "ssa",
        profile,
        PROFILES,
        sort=sort,
        greedy=greedy,
        chain=chain,
        epoch_start=epoch_start,
    )
    N, D = pop_size, problem.dim
    L = iterations(problem, N, s["horizon"])
    leaders = n_leaders or (N // 2 if s["half"] == "floor" else (N + 1) // 2)
    lb, ub = problem.box
    span = ub - lb
    X = problem.sample(rng, N)
    f = yield X
    food, f_food = keep_best(X, f)
    l = s["epoch_start"]
    while True:
        if s["sort"]:
            order = np.argsort(f, axis=-1, kind="stable")
            X, f = rows(X, order), np.take_along_axis(f, order, axis=-1)
        c1 = 2 * np.exp(-((4 * l / L) ** 2))
        c2, c3 = np.moveaxis(rng.random((2, leaders, D)), 1, 0)
        step = c1 * (span * c2 + lb)
        Xn = X.copy()
        Xn[:, :leaders] = food[:, None] + np.where(c3 < 0.5, step, -step)
        if s["chain"] == "sequential":
            for i in range(leaders, N):
                Xn[:, i] = (Xn[:, i] + Xn[:, i - 1]) / 2
        else:
            Xn[:, leaders:] = (X[:, leaders:] + X[:, leaders - 1 : -1]) / 2
        Xn = clip(problem, Xn)
        fn = yield Xn
        X, f = select(X, f, Xn, fn, s["greedy"])
        food, f_food = keep_best(X, f, food, f_food)
        l += 1
