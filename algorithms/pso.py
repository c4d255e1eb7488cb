"""Particle swarm optimization: global best, constant inertia weight."""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np

from algorithms._common import clip, iterations, resample, rows, select, switches
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {"v_max": 0.2, "v0": 0.0, "walls": "clip", "greedy": False},
    "mealpy": {"v_max": 0.0, "v0": 0.5, "walls": "resample", "greedy": True},
}


@lockstep
def pso(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    w: float = 0.4,
    c1: float = 2.0,
    c2: float = 2.0,
    w_start: float | None = None,
    profile: Literal["ref", "mealpy"] = "ref",
    v_max: float | None = None,
    v0: float | None = None,
    walls: Literal["clip", "resample"] | None = None,
    greedy: bool | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Global-best PSO (Kennedy & Eberhart 1995, doi:10.1109/ICNN.1995.488968) with inertia weight
    (Shi & Eberhart 1998, doi:10.1109/ICEC.1998.699146); spec section 2.

    V <- w V + c1 r1 (P - X) + c2 r2 (g - X), per-coordinate draws; the velocity is clamped to
    ``v_max`` x range (PSO-1: 0.2; 0 disables the clamp); X <- clip(X + V), the velocity untouched at the
    walls; personal bests with strict <. Velocities start at 0 (``v0`` x range for a uniform start).
    ``w_start`` turns w into a linear schedule from w_start down to w (PSO-2). The reference file's stale
    clipping index (PSO-3) is not reproduced. ``profile="mealpy"`` (OriginalPSO): random v0 in +-0.5 range,
    no clamp, uniform re-sampling at the walls, and the position replaced only when strictly better.
    Lockstep: positions, velocities and bests carry a leading runs axis; each run has its own global best.
    """
    s = switches("pso", profile, PROFILES, v_max=v_max, v0=v0, walls=walls, greedy=greedy)
    N, D = pop_size, problem.dim
    T = iterations(problem, N)
    span = problem.upper - problem.lower
    X = problem.sample(rng, N)
    V = rng.uniform(-s["v0"] * span, s["v0"] * span, (N, D)) if s["v0"] > 0 else np.zeros(X.shape)
    # The clamp's bounds: numbers when the box is a cube (np.clip is several times faster than with arrays).
    v_low, v_high = -s["v_max"] * problem.span, s["v_max"] * problem.span
    term, gap = np.empty((2, *X.shape))  # the velocity is updated in place, without temporaries
    f = yield X
    P, fP = X.copy(), f.copy()
    t = 0
    while True:
        g = rows(P, fP.argmin(axis=-1)[:, None])
        inertia = w if w_start is None else w_start - (w_start - w) * t / T
        # V <- w V + c1 r1 (P - X) + c2 r2 (g - X), the terms added in this order; r1 and r2 are
        # consecutive in a run's stream, so one draw (2, N, D) holds them.
        r = rng.random((2, N, D))
        V *= inertia
        for c, r_k, toward in ((c1, r[:, 0], P), (c2, r[:, 1], g)):
            np.multiply(r_k, c, out=term)
            term *= np.subtract(toward, X, out=gap)
            V += term
        if s["v_max"] > 0:
            np.clip(V, v_low, v_high, out=V)
        Xn = X + V
        Xn = resample(problem, rng, Xn) if s["walls"] == "resample" else clip(problem, Xn)
        fn = yield Xn
        X, f = select(X, f, Xn, fn, s["greedy"])
        P, fP = select(P, fP, X, f, greedy=True)  # personal bests
        t += 1
