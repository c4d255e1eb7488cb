"""Differential evolution, DE/rand/1/bin."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import (
    below,
    blend,
    clip,
    distinct_others,
    need_population,
    row_starts,
    select,
    switches,
)
from harness.evaluator import ProblemView
from harness.problem import scalar
from harness.streams import Streams, lockstep

PROFILES = {"ref": {"jrand": True, "strict": False}, "mealpy": {"jrand": False, "strict": True}}


@lockstep
def de(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    F: float = 0.5,
    CR: float = 0.5,
    profile: Literal["ref", "mealpy"] = "ref",
    jrand: bool | None = None,
    strict: bool | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Differential evolution DE/rand/1/bin (Storn & Price 1997, J. Global Optim. 11:341-359,
    doi:10.1023/A:1008202821328); spec section 1.

    Mutant X_r1 + F (X_r2 - X_r3) with r1, r2, r3 distinct and != i; binomial crossover with one forced
    coordinate j_rand (``jrand``); trials clipped to the box (DE-1); one-to-one greedy selection that accepts
    ties (DE-2; ``strict`` for mealpy's <). Generational: every trial is built from the same generation.
    ``profile="mealpy"`` sets mealpy's OriginalDE semantics (no j_rand, strict selection). Lockstep: every
    array has a leading runs axis.
    """
    s = switches("de", profile, PROFILES, jrand=jrand, strict=strict)
    need_population("de", pop_size, 4)
    N, D = pop_size, problem.dim
    X = problem.sample(rng, N)
    f = yield X
    first = row_starts(X.shape[:-1])[:, None]  # each run's first row among the runs' rows
    starts = row_starts(X.shape)  # each row's first entry in the runs' entries
    F, CR = scalar(F), scalar(CR)  # numpy takes a 0-d array faster than a Python float (same products)
    # A generation's uniforms, drawn at once in the order they are used: 3 per row for the donors, D per
    # row for the crossover's coins, one per row for j_rand.
    donors, coins = 3 * N, N * D
    draws = donors + coins + (N if s["jrand"] else 0)
    while True:
        u = rng.random(draws)
        # The donors' rows taken as (3, R, N, D), so that each of r1, r2, r3 is one contiguous block: numpy
        # runs twice as fast over those as over (R, 3, N, D) views.
        donor = distinct_others(u[:, :donors].reshape(-1, N, 3))
        x1, x2, x3 = X.reshape(-1, D).take(donor + first, axis=0)
        V = np.subtract(x2, x3, out=x2)  # x1 + F (x2 - x3) in x2's place
        V *= F
        V += x1
        cross = u[:, donors : donors + coins].reshape(X.shape) < CR
        if s["jrand"]:
            cross.reshape(-1).put(starts + below(u[:, donors + coins :], D), True)
        U = clip(problem, blend(cross, V, X))
        fu = yield U
        X, f = select(X, f, U, fu, greedy=True, ties=not s["strict"])
