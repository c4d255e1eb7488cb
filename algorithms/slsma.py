"""SLSMA, the self-learning slime mould algorithm of the seed study, with its ablation switches."""

from __future__ import annotations

import functools
import math
from collections.abc import Generator
from typing import Any, Literal

import numpy as np

from algorithms._common import (
    below,
    choice,
    clip,
    flat_index,
    keep_best,
    need_population,
    pick,
    resample,
    row_starts,
    rows,
    select,
)
from algorithms.sma import approach, restarts, weights
from harness.evaluator import ProblemView
from harness.streams import Streams, lockstep


def rank_donors(
    rng: Any, f: np.ndarray, offset: int = 0, ranks: tuple[np.ndarray, np.ndarray] | None = None
) -> np.ndarray:
    """Gong & Cai's ranking-based donors (Algorithm I, typos fixed: SL-7), drawn once per individual (SL-6).

    With rank 1 the best, P_j = (N - rank_j + offset) / N (SL-8: offset 0 gives the worst P = 0, so it is
    never r1 or r2); r1 ~ P over j != i, r2 ~ P over j not in {i, r1}, r3 uniform over the rest. The
    paper's rejection loops draw from these restricted categoricals; here each is drawn exactly with one
    uniform (inverse CDF over the allowed ranks, integer weights N P_j), so every run draws 3 uniforms per
    individual. ``ranks``: f's ``(order, position)`` when known (see ``ranking``). Returns an (..., N, 3)
    array of indices.
    """
    N = f.shape[-1]
    u = rng.random((N, 3))
    order, position = ranking(f) if ranks is None else ranks
    w, start, table = masses(N, offset)
    # r1: the excluded rank position of i, r2: those of i and r1, in ascending order
    k1 = weighted_pick(u[..., 0], w, start, table, [position])
    k2 = weighted_pick(u[..., 1], w, start, table, [np.minimum(position, k1), np.maximum(position, k1)])
    ranked, run = order.reshape(-1), row_starts(f.shape)[..., None]
    r1, r2 = ranked.take(k1 + run), ranked.take(k2 + run)
    # r3: uniform over the N - 3 others, the c-th smallest index not in {i, r1, r2} (mid: the median)
    i = np.arange(N)
    low, high = np.minimum(i, r1), np.maximum(i, r1)
    mid = np.maximum(low, np.minimum(high, r2))
    r3 = pick(u[..., 2], N - 3, [np.minimum(low, r2), mid, np.maximum(high, r2)])
    return np.stack([r1, r2, r3], axis=-1)


def ranking(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stable ranking of f: ``order`` (position k holds the individual of rank k + 1) and ``position``
    (each individual's rank position, order's inverse; SMA's weights read it too)."""
    order = np.argsort(f, axis=-1, kind="stable")
    return order, np.argsort(order, axis=-1)


@functools.cache
def masses(N: int, offset: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """N P by rank position (integers: exact masses), where each one's interval of the cumulative mass
    starts, and the inverse CDF as a table: the rank position of each integer point of the mass."""
    w = N - np.arange(1, N + 1) + offset
    cached = w, np.cumsum(w) - w, np.repeat(np.arange(N), w)
    for a in cached:
        a.flags.writeable = False
    return cached


def weighted_pick(
    u: np.ndarray, w: np.ndarray, start: np.ndarray, table: np.ndarray, excluded: list[np.ndarray]
) -> np.ndarray:
    """The rank position drawn with probability proportional to ``w`` among those not ``excluded`` (distinct
    positions, in ascending order), by inverse CDF: an integer point below the allowed mass, moved past the
    excluded positions' intervals, then looked up."""
    excluded_w = [w.take(e) for e in excluded]
    mass = table.size
    for we in excluded_w:
        mass = mass - we
    s = below(u, mass)
    for e, we in zip(excluded, excluded_w, strict=True):
        s += we * (s >= start.take(e))
    return table.take(s)


def from_sma(rng: Any, N: int, D: int, Cr: float, switch: str, forced: str) -> np.ndarray:
    """Which coordinates take the SMA component: u < Cr per coordinate plus the forced d_rand (SL-1, SL-2),
    or one coin per individual (``switch="individual"``)."""
    if switch == "individual":
        return np.repeat(rng.random((N, 1)) < Cr, D, axis=-1)
    u = rng.random((N, D + 1))  # D coins and the uniform that draws d_rand
    mask = u[..., :D] < Cr
    mask.reshape(-1).put(below(u[..., D], D) + row_starts(mask.shape), forced == "sma")
    return mask


def z_schedule(tau: Any, step: float) -> Any:
    """z_t = log10(1 + 0.8 exp((t + 1) / T)) (SL-9), with t/T = tau and 1/T = step in FE form."""
    return np.log10(1.0 + 0.8 * np.exp(tau + step))


@lockstep
def slsma(
    problem: ProblemView,
    rng: Streams,
    *,
    pop_size: int = 30,
    Cr: float = 0.5,
    xi: float = 0.1,
    eps: float = 1e-3,
    n_stag: int = 15,
    rank_de: bool | Literal["contraction"] = True,
    dynamic_z: bool = True,
    z: float = 0.03,
    perturbation: bool = True,
    switch: Literal["coordinate", "individual"] = "coordinate",
    forced: Literal["sma", "mutant"] = "sma",
    keep_p: bool = False,
    cb: Literal["a", "b", "one"] = "a",
    rand3: Literal["individual", "coordinate"] = "individual",
    rank_offset: int = 0,
    donors: Literal["any", "distinct_excl_i"] = "any",
    reset_stag: bool = False,
    relative_eps: bool = False,
    lam: Literal["point", "coordinate"] = "point",
    replace: Literal["unconditional", "greedy"] = "unconditional",
    walls: Literal["clip", "resample"] = "clip",
    restart: Literal["per_dimension", "scalar_diag"] = "per_dimension",
) -> Generator[np.ndarray, np.ndarray, None]:
    """Self-learning slime mould algorithm (SLSMA; the seed paper: Lu, Mankoe, Bi & Mubashiru, "A
    meta-cognitive swarm intelligence framework for resilient UAV navigation in GPS-denied and cluttered
    environments", sections 3-4, Algorithms I and II), with Gong & Cai's ranking-based mutation (IEEE Trans.
    Cybern. 43(6):2066-2081, 2013, doi:10.1109/TCYB.2013.2239988); spec section 11, decisions SL-1..SL-20.

    Per iteration (schedules in the evaluation fraction tau, spec 0.3): SMA weights from the cached fitness
    (SL-18); the SMA component S = X_b + vb (W X_A - X_B), vb ~ U(-a, a), a = atanh(1 - tau), donors per
    coordinate with replacement (SL-10, ``donors``); the rank-DE mutant M = X_r1 + F (X_r2 - X_r3) with
    ranking-based r1, r2 (SL-7, SL-8, ``rank_offset``) and F = 2 cb rho (SL-4, ``cb`` = "a" | "b" | "one";
    rho per individual, SL-5 ``rand3``); coordinates from S where u < Cr plus a forced d_rand (SL-1
    ``switch``, SL-2 ``forced``); SMA's p and vc X dropped (SL-3, ``keep_p`` restores them inside S); with
    probability z_t = log10(1 + 0.8 e^((t+1)/T)) a row restarts uniformly (SL-9, SL-17 ``restart``); clip
    (SL-16 ``walls``); evaluate; strict greedy (line 25) on cached fitness (SL-11). Stagnation: the
    best-so-far improved by less than eps (absolute, SL-13 ``relative_eps``) counts; after n_stag such
    iterations the k = round(xi N) worst rows are replaced by lambda X_b + (1 - lambda) R (SL-14 ``lam``,
    SL-15 ``replace``) and evaluated at once; the counter is not reset (SL-12 ``reset_stag``).

    Ablations of the three meta-cognitive layers: ``rank_de=False`` removes the rank-DE layer (every
    coordinate from the SMA component S, no crossover mask drawn); ``dynamic_z=False`` keeps z fixed at
    ``z``; ``perturbation=False``. ``rank_de="contraction"`` is the earlier reading of the first ablation:
    SMA's contraction vc X in the mutant's place, which pulls the (1 - Cr) share of coordinates towards the
    origin (on a shifted sphere it ends 5 orders of magnitude behind SMA), so it replaces the layer rather
    than removing it.

    Lockstep: every array has a leading runs axis; tau, the schedules (a, b, z_t), the best, the stagnation
    counter and the perturbation are per run (only the stagnant runs draw and evaluate the k points).
    """
    need_population("slsma", pop_size, 4)
    choice("slsma", "rank_de", rank_de, (True, False, "contraction"))
    choice("slsma", "switch", switch, ("coordinate", "individual"))
    choice("slsma", "forced", forced, ("sma", "mutant"))
    choice("slsma", "cb", cb, ("a", "b", "one"))
    choice("slsma", "rand3", rand3, ("individual", "coordinate"))
    choice("slsma", "donors", donors, ("any", "distinct_excl_i"))
    choice("slsma", "lam", lam, ("point", "coordinate"))
    choice("slsma", "replace", replace, ("unconditional", "greedy"))
    choice("slsma", "walls", walls, ("clip", "resample"))
    choice("slsma", "restart", restart, ("per_dimension", "scalar_diag"))
    N, D = pop_size, problem.dim
    k = max(1, math.floor(xi * N + 0.5))
    X = np.ascontiguousarray(problem.sample(rng, N))  # contiguous: the perturbation writes a flat view
    f = yield X
    x_best, f_best = keep_best(X, f)
    f_prev, stag = f_best, np.zeros(problem.runs, dtype=np.int64)
    lo, span = problem.box[0], problem.span
    while True:
        tau = problem.progress[:, None]  # per run, (R, 1)
        z_t = z_schedule(tau, N / problem.budget) if dynamic_z else z
        b = 1.0 - tau[..., None]
        a = np.arctanh(np.minimum(np.maximum(b, 0.0), 1.0 - 1e-12))  # np.clip, without its overhead
        ranks = ranking(f)  # once, for W and the ranking-based donors
        S = approach(rng, X, weights(f, rng, D, rank=ranks[1]), x_best, a, donors)
        if keep_p:
            with np.errstate(invalid="ignore"):
                p = np.nan_to_num(np.tanh(np.abs(f - f_best[:, None])), nan=1.0)
            S = np.where(rng.random((N, D)) < p[..., None], S, rng.uniform(-b, b, (N, D)) * X)
        if rank_de is True:
            r = rank_donors(rng, f, rank_offset, ranks)
            scale = {"a": a, "b": b, "one": 1.0}[cb]
            F = 2.0 * scale * rng.random((N, 1) if rand3 == "individual" else (N, D))
            donor = rows(X, r.swapaxes(-1, -2))  # (R, 3, N, D): each donor's rows contiguous
            M = donor[:, 1] - donor[:, 2]  # M = X_r1 + F (X_r2 - X_r3), in place
            M *= F
            M += donor[:, 0]
        elif rank_de == "contraction":
            M = rng.uniform(-b, b, (N, D)) * X
        # np.where rather than a masked copy: copyto walks a random mask's runs, mostly a single coordinate
        Y = S if rank_de is False else np.where(from_sma(rng, N, D, Cr, switch, forced), S, M)
        Y, _ = restarts(problem, rng, Y, z_t, restart)
        Y = resample(problem, rng, Y) if walls == "resample" else clip(problem, Y)
        fy = yield Y
        X, f = select(X, f, Y, fy, greedy=True)
        x_best, f_best = keep_best(X, f, x_best, f_best)
        with np.errstate(invalid="ignore"):  # no finite value yet: no gain either
            gain = np.where(f_best == f_prev, 0.0, np.abs(f_best - f_prev))
        stag = np.where(gain < (eps * np.abs(f_prev) if relative_eps else eps), stag + 1, 0)
        f_prev = f_best
        stagnant = perturbation & (stag >= n_stag)
        # Only the stagnant runs draw and evaluate, so a batch without any is skipped at no difference.
        if stagnant.any():
            # the k worst in row order: a truncated batch evaluates the first of them
            worst = np.sort(np.argsort(f, axis=-1, kind="stable")[:, -k:], axis=-1)
            v = rng.random((k, 1 + D if lam == "point" else 2 * D), where=stagnant)
            weight, mu = v[..., : v.shape[-1] - D], v[..., -D:]
            Z = weight * x_best[:, None] + (1.0 - weight) * (lo + mu * span)
            fz = yield Z, stagnant
            flat, at = flat_index(X, worst)
            f_worst = f.take(at)
            keep = stagnant[:, None] & (replace == "unconditional" or fz < f_worst)
            f.put(at, np.where(keep, fz, f_worst))
            flat[at] = np.where(keep[..., None], Z, flat.take(at, axis=0))
            x_best, f_best = keep_best(X, f, x_best, f_best)
            if reset_stag:
                stag = np.where(stagnant, 0, stag)


slsma_no_rankde = functools.partial(slsma, rank_de=False)
slsma_fixed_z = functools.partial(slsma, dynamic_z=False)
slsma_no_perturbation = functools.partial(slsma, perturbation=False)
slsma_no_rankde.__doc__ = (
    "SLSMA ablation: no rank-DE layer, every coordinate from the SMA move (rank_de=False)."
)
slsma_fixed_z.__doc__ = "SLSMA ablation: restart probability fixed at z = 0.03 (dynamic_z=False)."
slsma_no_perturbation.__doc__ = "SLSMA ablation: no stagnation-triggered perturbation (perturbation=False)."
