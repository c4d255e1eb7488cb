"""Slime mould algorithm. Its weights and its move are shared with the SMA variants.

The helpers are generic over leading axes: with a lockstep source (``harness.streams.Streams``) every array
carries the runs axis first, with a ``numpy.random.Generator`` they are one run's arrays.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Generator
from typing import Any, Literal

import numpy as np

from algorithms._common import below, choice, clip, iterations, keep_best, pick, switches
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep

PROFILES = {
    "ref": {"horizon": "budget", "restart": "per_dimension", "plus_group": "half", "weight_best": "iteration",
            "donors": "any", "epoch_start": 1},
    "mealpy": {"horizon": "epochs", "restart": "per_dimension", "plus_group": "half_plus_one",
               "weight_best": "global", "donors": "distinct_excl_i", "epoch_start": 1},
}  # fmt: skip


def coordinates(X: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Per coordinate, X[..., index[..., i, d], d] for ``index`` (..., m, D): donors drawn per (i, d)."""
    flat = index * X.shape[-1]
    flat += coordinate_offsets(X.shape, index.shape[-2])
    return X.reshape(-1).take(flat)


@functools.cache
def coordinate_offsets(shape: tuple[int, ...], m: int) -> np.ndarray:
    """The flat position of coordinate d of each run's row 0, for every (i, d) of an (..., m, D) index:
    a whole array, so that adding it is one contiguous loop (a broadcast one loops D at a time)."""
    *lead, n, D = shape
    runs = (np.arange(math.prod(lead)) * (n * D)).reshape((*lead, 1, 1))
    offsets = np.ascontiguousarray(np.broadcast_to(runs + np.arange(D), (*lead, m, D)))
    offsets.flags.writeable = False
    return offsets


def weights(
    f: np.ndarray,
    rng: Any,
    dim: int,
    *,
    plus: int | None = None,
    best: Any = None,
    rank: np.ndarray | None = None,
) -> np.ndarray:
    """The SMA weight matrix W (..., N, D): 1 +- omega log10(ratio + 1) with omega ~ U(0, 1) per (i, d).

    ratio = (f_i - bF) / (wF - bF) (0 when wF = bF), bF and wF from this population (``best`` (...,)
    replaces bF, mealpy's global best). The first ``plus`` individuals by rank (stable sort; default
    floor(N/2)) take "+", the rest "-" (``rank``: each one's 0-based rank, when known). Non-finite values
    count as the worst (ratio 1).
    """
    N = f.shape[-1]
    plus = N // 2 if plus is None else plus
    finite = np.isfinite(f)
    if best is None:
        bF = f.min(axis=-1, where=finite, initial=np.inf, keepdims=True)
    else:
        bF = np.asarray(best, dtype=float)[..., None]
    wF = f.max(axis=-1, where=finite, initial=-np.inf, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(wF > bF, (f - bF) / (wF - bF), 0.0)
    ratio = np.where(finite, np.maximum(ratio, 0.0), 1.0)
    if rank is None:
        rank = np.argsort(np.argsort(f, axis=-1, kind="stable"), axis=-1)  # 0 the best
    sign = np.where(rank < plus, 1.0, -1.0)
    W = (sign * np.log10(ratio + 1.0))[..., None] * rng.random((N, dim))
    W += 1.0
    return W


def draw_donors(u: np.ndarray, n: int, rule: str) -> tuple[np.ndarray, np.ndarray]:
    """Row indices A, B per (i, d) from uniforms u (..., n, dim, 2): with replacement (``"any"``, the
    code) or distinct and != i (mealpy)."""
    if rule != "distinct_excl_i":
        return below(u[..., 0], n), below(u[..., 1], n)
    i = np.arange(n)[:, None]
    # Shift the draws past i and past each other: uniform over the allowed indices.
    A = pick(u[..., 0], n - 1, [i])
    return A, pick(u[..., 1], n - 2, [np.minimum(A, i), np.maximum(A, i)])


def approach(
    rng: Any, X: np.ndarray, W: np.ndarray, x_best: np.ndarray, a: Any, donor_rule: str = "any"
) -> np.ndarray:
    """SMA's approach to food, X_b + vb (W X_A - X_B), with vb ~ U(-a, a) and donors A, B per (i, d);
    ``a`` a scalar or per run (..., 1, 1). One draw: vb's uniform and the two donors' per (i, d)."""
    N, D = X.shape[-2:]
    u = rng.random((N, D, 3))
    # numpy's formula for uniform(-a, a), -a + (a - -a) u, with the sum in place (x - a is -a + x exactly)
    vb = u[..., 0] * (a - -a)
    vb -= a
    A, B = draw_donors(u[..., 1:], N, donor_rule)
    S = W * coordinates(X, A)
    S -= coordinates(X, B)
    S *= vb
    S += x_best[..., None, :]
    return S


def restarts(
    problem: ProblemView, rng: Any, X: np.ndarray, z: Any, rule: str = "per_dimension"
) -> tuple[np.ndarray, np.ndarray]:
    """Each row of X (..., N, D) restarts with probability z (a scalar or per run (..., 1)) at a uniform
    point of the box: per dimension (SMA-1), or on the diagonal (``"scalar_diag"``, the code's scalar
    draw). Returns X, its restarted rows replaced in place, and which restarted. One draw per row, its
    coin and its point, for every row, so that every run draws the same numbers whatever restarts."""
    N = X.shape[-2]
    u = rng.random((N, 1 + (problem.dim if rule == "per_dimension" else 1)))
    restarted = u[..., 0] < z
    X[restarted] = problem.box[0] + u[restarted][:, 1:] * problem.span
    return X, restarted


def move(
    problem: ProblemView,
    rng: Any,
    X: np.ndarray,
    f: np.ndarray,
    W: np.ndarray,
    x_best: np.ndarray,
    f_best: Any,
    tau: Any,
    *,
    z: float,
    restart: str = "per_dimension",
    donor_rule: str = "any",
    otherwise: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One SMA move from one snapshot (0.4); returns the new positions and which rows restarted.

    With probability z a row restarts uniformly (SMA-1: per dimension; ``"scalar_diag"``: the code's one
    scalar, on the box diagonal). Otherwise per (i, d): with probability p_i = tanh|f_i - DF| it approaches
    the food, X_b + vb (W X_A - X_B) with vb ~ U(-a, a), a = atanh(1 - tau), else it contracts to vc X with
    vc ~ U(-b, b), b = 1 - tau, or takes ``otherwise`` (a variant's replacement for the contraction).
    ``tau`` and ``f_best`` are scalars or per run (...,).
    """
    N, D = X.shape[-2:]
    b = (1.0 - np.asarray(tau, dtype=float))[..., None, None]
    a = np.arctanh(np.minimum(b, 1.0 - 1e-12))
    with np.errstate(invalid="ignore"):
        p = np.tanh(np.abs(f - np.asarray(f_best)[..., None]))
    p = np.where(np.isnan(p), 1.0, p)  # both infinite: no information, search around the best
    S = approach(rng, X, W, x_best, a, donor_rule)
    if otherwise is None:
        otherwise = rng.uniform(-b, b, (N, D))
        otherwise *= X  # vc X
    Xn = np.where(rng.random((N, D)) < p[..., None], S, otherwise)
    return restarts(problem, rng, Xn, z, restart)


@lockstep
def sma(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    z: float = 0.03,
    profile: Literal["ref", "mealpy"] = "ref",
    restart: Literal["per_dimension", "scalar_diag"] | None = None,
    plus_group: Literal["half", "half_plus_one"] | None = None,
    weight_best: Literal["iteration", "global"] | None = None,
    donors: Literal["any", "distinct_excl_i"] | None = None,
    epoch_start: int | None = None,
) -> Generator[np.ndarray, np.ndarray, None]:
    """Slime mould algorithm (Li, Chen, Wang, Heidari & Mirjalili 2020, Future Gener. Comput. Syst.
    111:300-323, doi:10.1016/j.future.2020.03.055); spec section 7, official code.

    Weights from the current population's ranks with log10 (the first floor(N/2) by rank take "+"); the
    global best (X_b, DF) updated when the iteration best improves; a = atanh(1 - t/T), b = 1 - t/T for
    t = 1..T; per-coordinate p switch and donors drawn with replacement; restarts per dimension (SMA-1,
    ``restart="scalar_diag"`` for the code's diagonal); no greedy selection; one snapshot per move (0.4).
    ``profile="mealpy"`` (OriginalSMA): "+" group N/2 + 1, weights against the global best, donors distinct
    and != i, T = mealpy's epoch count floor(B/N) - 1 (``horizon="epochs"``). Lockstep: every array has a
    leading runs axis, each run has its own global best; t is common to the runs (N evaluations each).
    """
    s = switches(
        "sma", profile, PROFILES, restart=restart, plus_group=plus_group,
        weight_best=weight_best, donors=donors, epoch_start=epoch_start,
    )  # fmt: skip
    choice("sma", "restart", s["restart"], ("per_dimension", "scalar_diag"))
    choice("sma", "plus_group", s["plus_group"], ("half", "half_plus_one"))
    choice("sma", "weight_best", s["weight_best"], ("iteration", "global"))
    choice("sma", "donors", s["donors"], ("any", "distinct_excl_i"))
    N, D = pop_size, problem.dim
    T = iterations(problem, N, s["horizon"])
    plus = N // 2 + (s["plus_group"] == "half_plus_one")
    X = problem.sample(rng, N)
    x_best, f_best = X[:, 0].copy(), np.full(problem.runs, np.inf)
    t = s["epoch_start"]
    while True:
        f = yield X
        x_best, f_best = keep_best(X, f, x_best, f_best)
        W = weights(f, rng, D, plus=plus, best=f_best if s["weight_best"] == "global" else None)
        # past mealpy's epoch count (the harness's last, truncated batches) the schedules stay at their end
        Xn, _ = move(problem, rng, X, f, W, x_best, f_best, min(t / T, 1.0), z=z, restart=s["restart"],
                     donor_rule=s["donors"])  # fmt: skip
        X = clip(problem, Xn)
        t += 1
