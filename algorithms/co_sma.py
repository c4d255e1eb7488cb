"""CO-SMA, chaos-opposition-enhanced SMA: the spec's provisional reading (reconstructed)."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np

from algorithms._common import below, clip, keep_best, select
from algorithms.sma import move, weights
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

_FIXED_POINTS = (0.0, 0.25, 0.5, 0.75, 1.0)


def chaos_seed(rng: Any, dim: int) -> np.ndarray:
    """beta_0 ~ U(0, 1) per coordinate, off the fixed points of the logistic map: a uniform that lands on
    one (4 of the 2^53 values the draw takes) moves to the next double, so every run draws dim uniforms."""
    beta = rng.random(dim)
    return np.where(np.isin(beta, _FIXED_POINTS), np.nextafter(beta, 1.0), beta)


@lockstep
def co_sma(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    z: float = 0.03,
    cr_opposition: float = 0.5,
    chaotic_points: int = 1,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Chaos-opposition-enhanced SMA [RECONSTRUCTED] (Rizk-Allah, Hassanien & Song 2022, ISA Trans.
    121:191-205, doi:10.1016/j.isatra.2021.04.011); spec section 9 ``CO-SMA-prov`` and clarification 4.

    Only the abstract is available, so this is the spec's provisional reading. Per iteration: evaluate;
    crossover-opposition (COS): a binomial crossover (``cr_opposition``, forced d_rand) of X_i with its
    opposite lb + ub - X_i, clipped, evaluated, the better of the two kept; chaotic search (CSS) around the
    best: one logistic orbit beta <- 4 beta (1 - beta) per coordinate for the whole run, candidates
    (1 - lambda) X_b + lambda (lb + beta (ub - lb)) with lambda = 1 - tau, a candidate that beats the best
    replacing the worst individual; then the reference SMA move. About 2N + K evaluations per iteration, so
    every schedule reads the evaluation fraction tau. Lockstep: every array has a leading runs axis; tau,
    the orbit, the best and the replacements are per run.
    """
    N, D = pop_size, problem.dim
    lb, ub = problem.box
    X = problem.sample(rng, N)
    beta = chaos_seed(rng, D)
    x_best, f_best = X[:, 0].copy(), np.full(problem.runs, np.inf)
    while True:
        f = yield X
        # COS: opposition-based crossover, greedy against the current point
        u = rng.random((N, D + 1))  # D coins and the uniform that draws d_rand
        cross = (u[..., :D] < cr_opposition) | (np.arange(D) == below(u[..., D:], D))
        Xc = clip(problem, np.where(cross, lb + ub - X, X))
        fc = yield Xc
        X, f = select(X, f, Xc, fc, greedy=True)
        x_best, f_best = keep_best(X, f, x_best, f_best)
        # CSS: chaotic local search around the best, shrinking with the budget
        lam = 1.0 - problem.progress[:, None]
        for _ in range(chaotic_points):
            beta = 4.0 * beta * (1.0 - beta)
            candidate = (1.0 - lam) * x_best + lam * (lb + beta * problem.span)
            fk = (yield candidate[:, None])[:, 0]
            better = fk < f_best
            at_worst = (np.arange(N) == np.argmax(f, axis=-1)[:, None]) & better[:, None]
            np.copyto(f, fk[:, None], where=at_worst)
            np.copyto(X, candidate[:, None], where=at_worst[..., None])
            x_best, f_best = np.where(better[:, None], candidate, x_best), np.where(better, fk, f_best)
        Xn, _ = move(problem, rng, X, f, weights(f, rng, D), x_best, f_best, problem.progress, z=z)
        X = clip(problem, Xn)


co_sma.reconstructed = True
