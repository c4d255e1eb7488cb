"""Grey wolf optimizer."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import choice, clip, iterations, rows, select, switches
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {"horizon": "budget", "leaders": "code", "greedy": False, "epoch_start": 0},
    "mealpy": {"horizon": "epochs", "leaders": "top3_current", "greedy": True, "epoch_start": 1},
}


def update_leaders(scores: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The reference code's sequential leader rule (GWO-1), no demotion, per run.

    The code walks the population once: f_i < alpha takes alpha; else alpha < f_i < beta takes beta; else
    beta < f_i < delta takes delta. ``scores`` (..., 3) are the leaders' fitness before the walk, ``f``
    (..., N) the population's. Returns the scores after it and which row each leader took (-1: it keeps
    its position from before).

    Without the loop: each leader only ever decreases, and a value that fails its leader's test leaves the
    minimum of the values that pass it unchanged, so the leader after step i is the running minimum of its
    score and the values up to i that passed its test. The test of the leader below at step i may read
    that leader after step i rather than before: a value that changed it took it, and is not tested below
    (f_i > f_i fails). A leader's row is the first where the minimum is attained, when it beats its score.
    """
    low, first = np.empty(scores.shape), np.empty(scores.shape, dtype=np.int64)
    passing = f  # alpha's test lets every value through
    for k in range(3):
        running = np.minimum.accumulate(passing, axis=-1)
        low[..., k], first[..., k] = running[..., -1], passing.argmin(axis=-1)
        if k < 2:
            above = np.minimum(running, scores[..., k, None])  # leader k after each step
            passing = np.where(f > above, f, np.inf)
    took = low < scores
    return np.where(took, low, scores), np.where(took, first, -1)


def a_schedule(t: int, T: int) -> float:
    """a = 2 - 2t/T: from 2 at t = 0 down to 2/T at t = T - 1 (it never reaches 0)."""
    return 2.0 - 2.0 * t / T


@lockstep
def gwo(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    profile: Literal["ref", "mealpy"] = "ref",
    leaders: Literal["code", "top3", "top3_current"] | None = None,
    greedy: bool | None = None,
    epoch_start: int | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Grey wolf optimizer (Mirjalili, Mirjalili & Lewis 2014, Adv. Eng. Softw. 69:46-61,
    doi:10.1016/j.advengsoft.2013.12.007); spec section 3, reference-code order.

    Persistent leaders alpha, beta, delta updated by the code's sequential rule without demotion (GWO-1,
    ``leaders="code"``; ``"top3"``: the three best of the leaders and the population, with demotion;
    ``"top3_current"``: the three best of the current population). Leaders still unset after a pass take the
    population's best in order (GWO-2). a = 2 - 2t/T; fresh r1, r2 per (i, d) and leader; the new position is
    the mean of the three leader moves; no greedy selection (``greedy`` for mealpy's). ``profile="mealpy"``
    (OriginalGWO): current-population top 3, greedy, epochs counted from 1, a over mealpy's epoch
    count floor(B/N) - 1 (``horizon="epochs"``). Lockstep: each run has its own leaders.
    """
    s = switches("gwo", profile, PROFILES, leaders=leaders, greedy=greedy, epoch_start=epoch_start)
    choice("gwo", "leaders", s["leaders"], ("code", "top3", "top3_current"))
    N, D = pop_size, problem.dim
    T = iterations(problem, N, s["horizon"])
    X = problem.sample(rng, N)
    scores, L = np.full((problem.runs, 3), np.inf), np.zeros((problem.runs, 3, D))
    A, Y = np.empty((2, problem.runs, N, D))  # a leader's move is computed in place, without temporaries
    f = yield X
    t = 0
    while True:
        if s["leaders"] == "code":
            scores, idx = update_leaders(scores, f)
            L = np.where((idx >= 0)[..., None], rows(X, np.maximum(idx, 0)), L)
            unset = scores == np.inf  # GWO-2: seed unset leaders with the population's best, in order
            if unset.any():  # in practice only while no wolf has a finite value
                top = np.argsort(f, axis=-1, kind="stable")[:, :3]
                scores = np.where(unset, np.take_along_axis(f, top, axis=-1), scores)
                L = np.where(unset[..., None], rows(X, top), L)
        elif s["leaders"] == "top3":
            pool_f, pool_x = np.concatenate([scores, f], axis=-1), np.concatenate([L, X], axis=-2)
            best = np.argsort(pool_f, axis=-1, kind="stable")[:, :3]
            scores, L = np.take_along_axis(pool_f, best, axis=-1), rows(pool_x, best)
        else:
            top = np.argsort(f, axis=-1, kind="stable")[:, :3]
            scores, L = np.take_along_axis(f, top, axis=-1), rows(X, top)
        a = a_schedule(t + s["epoch_start"], T)
        # r1 (for A) then r2 (for C) per leader and wolf: a run's stream is one sequence, so one draw
        # (6, N, D) is the two draws (3, N, D) in their order
        r = rng.random((6, N, D))
        # One leader's move at a time, in place: its arrays stay in cache, where all three leaders' did not.
        Xn = np.empty(X.shape)
        for k, move in enumerate((Xn, Y, Y)):
            leader = L[:, k, None]  # (R, 1, D) against the moves (R, N, D)
            # A = a (2 r1 - 1), computed as (2 a) (r1 - 1/2): both subtractions and doublings are exact,
            # so both round the one product
            np.subtract(r[:, k], 0.5, out=A)
            A *= 2 * a
            # C leader = (2 r2) leader, as r2 (2 leader): doubling is exact, so both round one product
            np.multiply(r[:, 3 + k], 2 * leader, out=Y)
            Y -= X
            np.abs(Y, out=Y)
            Y *= A
            np.subtract(leader, Y, out=move)  # leader - A |C leader - X|
            if k:
                Xn += move  # the moves summed in their order
        Xn /= 3  # the mean of the three moves
        Xn = clip(problem, Xn)
        fn = yield Xn
        X, f = select(X, f, Xn, fn, s["greedy"])
        t += 1
