"""Pieces every optimizer uses: profiles, the nominal iteration count, wall handling, distinct donors."""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from harness.errors import HarnessError
from harness.evaluator import ProblemView


def switches(algorithm: str, profile: str, table: dict[str, dict[str, Any]], **given: Any) -> dict[str, Any]:
    """Resolve switches: an explicitly given value wins, ``None`` takes the profile's (spec section 0.7); a
    switch of the profile that is no parameter (mealpy's epoch count, say) is the profile's alone."""
    if profile not in table:
        raise HarnessError(f"{algorithm}: unknown profile {profile!r} (valid: {', '.join(table)})")
    return {**table[profile], **{k: v for k, v in given.items() if v is not None}}


def choice(algorithm: str, name: str, value: Any, valid: tuple[Any, ...]) -> Any:
    if value not in valid:
        raise HarnessError(f"{algorithm}: {name} must be one of {', '.join(map(repr, valid))}, got {value!r}")
    return value


def iterations(problem: ProblemView, pop_size: int, horizon: str = "budget") -> int:
    """The nominal iteration count of every t/T schedule, at least 1: T = floor(B / N) (spec 0.3), or
    mealpy's epoch count floor(B / N) - 1 (``horizon="epochs"``: its first N evaluations are the initial
    population, outside the epochs)."""
    return max(1, problem.budget // pop_size - (horizon == "epochs"))


def uniform(problem: ProblemView, rng: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Uniform points in the box (numpy's formula for ``uniform(lower, upper)``, faster for array bounds);
    ``shape`` is one run's, a lockstep source adds the runs axis."""
    return problem.box[0] + problem.span * rng.random(shape)


def clip(problem: ProblemView, X: np.ndarray) -> np.ndarray:
    lo, hi = problem.bounds_like(X.shape)
    return np.minimum(np.maximum(X, lo), hi)


def blend(mask: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.where(mask, a, b)`` for float arrays of one shape, contiguous along their last axis, by bit
    operations: b ^ ((b ^ a) & m), m all ones where mask holds, is a there and b elsewhere, bit for bit.
    np.where branches on every entry, and a random mask (a crossover's) has it mispredict half of them:
    two to three times slower."""
    bits = b.view(np.int64)
    m = np.negative(mask.view(np.int8), dtype=np.int64)  # True (1) -> all ones, False -> 0
    out = np.bitwise_xor(bits, a.view(np.int64))
    out &= m
    out ^= bits
    return out.view(float)


def resample(problem: ProblemView, rng: Any, X: np.ndarray) -> np.ndarray:
    """mealpy's wall handling for some algorithms: coordinates outside the box are drawn anew, uniformly."""
    lo, hi = problem.box
    fresh = uniform(problem, rng, X.shape[1:] if problem.lockstep else X.shape)
    return np.where((lo > X) | (hi < X), fresh, X)


def distinct_others(u: np.ndarray) -> np.ndarray:
    """For each row i of n rows, k distinct indices drawn uniformly from {0..n-1} \\ {i}, from the rows' k
    uniforms each, u (..., n, k): shape (k, ..., n), the j-th indices of all rows in one contiguous block
    (numpy runs several times faster over those than over the columns of (..., n, k)). The j-th index is
    the c-th smallest of the indices not yet taken, c uniform over the n - 1 - j of them: each ordered
    k-tuple has the same probability, with no n x n sort.

    The picks are made among the n - 1 positions of row i's others (``_positions``), then mapped to indices
    at once (index p + (p >= i) at position p keeps their order, so the picks are the same): no pick is
    shifted past i. For a small population the positions of every tuple of c are computed once and looked
    up (one ``take`` instead of a dozen passes; the same positions)."""
    n, k = u.shape[-2:]
    lead = u.shape[:-2]
    # The products u m of all picks of all rows as one run per leading index (numpy loops over (..., n, k)
    # k at a time), c = floor(u m).
    um = u.reshape(*lead, n * k) * _choices(n, k)
    table = _position_table(n, k)
    if table is None:
        c = um.astype(np.int64).reshape(*lead, n, k)
        p = _positions(np.moveaxis(c, -1, 0).copy())
    else:
        # Each row's tuple of c numbered by one product with the radix weights, exact in floats (small
        # integers), then looked up.
        c = np.floor(um, out=um).reshape(-1, k)
        p = table.take(c.dot(_radix(n, k)).astype(np.intp).reshape(*lead, n), axis=1)
    p += p >= _index(n)  # positions to indices
    return p


def _positions(c: np.ndarray) -> np.ndarray:
    """The positions of k picks among the others, c (k, ...) in place: the j-th is the c_j-th position not
    taken by the picks before it."""
    taken: list[np.ndarray] = []  # per row, the taken positions in ascending order
    for j in range(len(c)):
        picked = shift_past(c[j], taken)
        if j == len(c) - 1:
            break
        merged = []
        for t in taken:  # insert the pick, keeping the order
            merged.append(np.minimum(t, picked))
            picked = np.maximum(t, picked)
        taken = [*merged, picked]
    return c


TABLE_ENTRIES = 1 << 16  # tuples of c a position table may hold (n = 30, k = 3: 21,924)


def _sizes(n: int, k: int) -> tuple[int, ...]:
    """How many positions the j-th pick of ``distinct_others`` chooses from: n - 1 - j."""
    return tuple(n - 1 - j for j in range(k))


@functools.cache
def _position_table(n: int, k: int) -> np.ndarray | None:
    """``_positions`` of every tuple of c, (k, tuples), the tuples in C order (at ``_radix``'s numbers);
    ``None`` where there are more than ``TABLE_ENTRIES``."""
    sizes = _sizes(n, k)
    if math.prod(sizes) > TABLE_ENTRIES:
        return None
    # In the smallest integers that hold an index (int8 for n <= 128): its lookups then stay in the cache.
    table = _positions(np.indices(sizes).reshape(k, -1)).astype(np.min_scalar_type(-n))
    table.flags.writeable = False
    return table


@functools.cache
def _radix(n: int, k: int) -> np.ndarray:
    """The weights that number a tuple of c in C order: c @ _radix is its column in ``_position_table``."""
    sizes = _sizes(n, k)
    return np.array([math.prod(sizes[j + 1 :]) for j in range(k)], dtype=float)


@functools.cache
def _choices(n: int, k: int) -> np.ndarray:
    """``_sizes`` as floats, repeated for n rows (u times an int array would convert it to floats on every
    call; the products are the same)."""
    choices = np.tile(np.array(_sizes(n, k), dtype=float), n)
    choices.flags.writeable = False
    return choices


@functools.cache
def _index(n: int) -> np.ndarray:
    index = np.arange(n)
    index.flags.writeable = False
    return index


def below(u: np.ndarray, n: Any) -> np.ndarray:
    """Integers uniform on {0..n-1} from uniforms u on [0, 1) (``n`` broadcasts): one uniform per integer,
    a fixed number of draws whatever the group."""
    return (u * n).astype(np.int64)


def pick(u: np.ndarray, m: Any, excluded: list[np.ndarray]) -> np.ndarray:
    """The index a redraw-while-excluded loop over {0..m + len(excluded) - 1} gives, from one uniform u:
    the c-th allowed index, c = floor(u m) uniform over the m allowed, shifted past each excluded index
    at or below it (``excluded`` distinct, in ascending order; an index past the range is no exclusion)."""
    return shift_past(below(u, m), excluded)


def shift_past(c: np.ndarray, excluded: list[np.ndarray]) -> np.ndarray:
    """c, in place, moved past each excluded index at or below it (``excluded`` distinct, ascending)."""
    for e in excluded:
        c += c >= e
    return c


def flat_index(X: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """X as (runs x n, D) rows and ``index`` (..., m, ...) made global: each run's offset added."""
    return X.reshape(-1, X.shape[-1]), index + _offsets(X.shape[:-2], X.shape[-2], index.ndim)


@functools.cache
def row_starts(shape: tuple[int, ...]) -> np.ndarray:
    """The flat position of each row's first entry in a C-ordered array of ``shape``: (..., N)."""
    starts = np.arange(0, math.prod(shape), shape[-1]).reshape(shape[:-1])
    starts.flags.writeable = False
    return starts


@functools.cache
def _offsets(lead: tuple[int, ...], n: int, ndim: int) -> np.ndarray:
    """Each run's first row in (runs x n) rows, shaped to broadcast against an index of ``ndim`` axes."""
    return row_starts((*lead, n)).reshape(lead + (1,) * (ndim - len(lead)))


def rows(X: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Rows ``index`` (..., m) of each run's population X (..., n, D): (..., m, D), by one flat ``take``
    (several times cheaper than ``take_along_axis`` or fancy indexing over two axes)."""
    flat, at = flat_index(X, index)
    return flat.take(at, axis=0)


def need_population(algorithm: str, pop_size: int, minimum: int) -> None:
    if pop_size < minimum:
        raise HarnessError(f"{algorithm} needs pop_size >= {minimum}, got {pop_size}")


def keep_best(X: np.ndarray, f: np.ndarray, x_best: Any = None, f_best: Any = np.inf) -> tuple[Any, Any]:
    """The best-so-far after seeing (X, f), per run, replaced only when strictly better (spec 0.6); without
    a previous best, the population's best. Shapes (..., D) and (...)."""
    i = f.argmin(axis=-1)[..., None]
    xi = rows(X, i)[..., 0, :]
    fi = f.min(axis=-1)  # the value at the first minimum (no NaN here: the evaluator made them +inf)
    if x_best is None:
        return xi, fi
    better = fi < f_best
    return np.where(better[..., None], xi, x_best), np.where(better, fi, f_best)


def select(
    X: np.ndarray, f: np.ndarray, Xn: np.ndarray, fn: np.ndarray, greedy: bool, ties: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The next population: the moved one, or (``greedy``) each point replaced, in place, only when strictly
    better (``ties``: also when equal, DE's rule)."""
    if not greedy:
        return Xn, fn
    moved = fn <= f if ties else fn < f
    if X.flags.c_contiguous and Xn.flags.c_contiguous and X.dtype == Xn.dtype:
        np.copyto(_records(X), _records(Xn), where=moved)
    else:
        np.copyto(X, Xn, where=moved[..., None])
    np.copyto(f, fn, where=moved)
    return X, f


def _records(a: np.ndarray) -> np.ndarray:
    """A C-contiguous array's rows as single items (a view of the same bytes): copying whole rows by a row
    mask runs twice as fast as by the mask broadcast over the columns."""
    return a.view(np.dtype((np.void, a.shape[-1] * a.itemsize)))[..., 0]
