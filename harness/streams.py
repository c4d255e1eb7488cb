"""Runs in lockstep: the per-run random source, and the mark of an optimizer written for it.

A lockstep optimizer computes a group of R runs of one cell at once: it yields ``(R, n, D)`` and receives
``(R, n)``. Its random numbers come from ``Streams``, which takes run r's draws from run r's own generator
only, so every run consumes exactly the numbers it would consume in a group of one: a run's result never
depends on its group. A draw can be limited to some runs (``where``, an ``(R,)`` mask): the other runs'
streams do not advance and their entries are 0.

Every draw is made from each run's sequence of uniform doubles (``Generator.random``, one 64-bit word per
double), read from a block buffered per run: one slice serves all runs, where a call per run and draw
would cost more than the arithmetic it feeds. Other distributions are transforms of those uniforms
(integers floor(high u), normals by the inverse normal CDF, Cauchy by tan(pi (u - 1/2))), so a run's
numbers depend only on how many it has taken, never on when its buffer was refilled.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
from scipy.special import ndtri

F = TypeVar("F", bound=Callable[..., Any])

Size = int | tuple[int, ...]
# Doubles buffered per run at a refill (a masked draw moves up to this many per run). Large enough that
# a generator's per-call cost (about 2 us) stays small beside its 3-4 ns per double: with 4096, the
# refills of SMA runs (16 runs, CEC 2017 F1) cost 1.2 (D = 10) to 1.5 (D = 30) times as much per double.
BLOCK = 16384


def lockstep(fn: F) -> F:
    """Mark a generator function as a lockstep optimizer (``(R, n, D)`` batches, a ``Streams`` source)."""
    fn.lockstep = True  # type: ignore[attr-defined]
    return fn


def is_lockstep(fn: Callable[..., Any]) -> bool:
    """Whether ``fn`` (or the function a ``functools.partial`` wraps) is a lockstep optimizer."""
    while isinstance(fn, functools.partial):
        fn = fn.func
    return bool(getattr(fn, "lockstep", False))


def _shape(size: Size) -> tuple[int, ...]:
    return (int(size),) if isinstance(size, int | np.integer) else tuple(int(s) for s in size)


class Streams:
    """R random streams, one per run, with draws named as ``numpy.random.Generator``'s and a leading runs
    axis: ``streams.random((n, D))`` is ``(R, n, D)``, row r from run r's stream."""

    def __init__(self, generators: Sequence[np.random.Generator]) -> None:
        self._generators = list(generators)
        self.runs = len(self._generators)
        self._lead = (self.runs,)  # the runs axis of every draw's shape
        self._buffer = np.empty((self.runs, 0))
        # Every run's next unread number stands at column ``_at`` of its row, so that a draw is one slice;
        # row r holds ``_filled[r]`` numbers, at least ``_width`` of them.
        self._at = 0
        self._width = 0
        self._filled = np.zeros(self.runs, dtype=np.int64)

    def _take(self, k: int, where: np.ndarray | None) -> np.ndarray:
        """The next k uniforms of each run (of the runs in ``where``; zeros for the others): (R, k)."""
        at = self._at
        if at + k > self._width:
            self._refill(k)
            at = 0
        if where is not None:
            where = np.asarray(where, dtype=bool)
        if where is None or where.all():
            self._at = at + k
            return self._buffer[:, at : at + k]
        out = np.where(where[:, None], self._buffer[:, at : at + k], 0.0)
        if k:
            # The runs that drew close their rows over the numbers they took: every run's next number is
            # at column ``_at`` again (a shift of the rest of those rows, instead of a position per run
            # and a gather at every later draw), row by row: a contiguous move of what the row holds.
            drew = np.flatnonzero(where)
            for r, end in zip(drew.tolist(), self._filled[drew].tolist(), strict=True):
                row = self._buffer[r]
                row[at : end - k] = row[at + k : end]
            self._filled[drew] -= k
            self._width = int(self._filled.min())
        return out

    def _refill(self, k: int) -> None:
        """Drop what every run has read and append fresh uniforms to each run's unread ones, up to a common
        width (each run's sequence is its generator's, whatever the chunks it is drawn in)."""
        at, filled, common = self._at, self._filled.tolist(), self._width
        width = max(BLOCK, k + max(filled) - at)
        new = np.empty((self.runs, width))
        new[:, : common - at] = self._buffer[:, at:common]  # what every row holds, in one copy
        for r, g in enumerate(self._generators):
            kept = filled[r] - at
            if filled[r] > common:
                new[r, common - at : kept] = self._buffer[r, common : filled[r]]
            g.random(width - kept, out=new[r, kept:])
        self._buffer, self._at, self._width = new, 0, width
        self._filled[:] = width

    def random(self, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """Uniform on [0, 1)."""
        if type(size) is int and size >= 0:
            return self._take(size, where)
        if type(size) is tuple and len(size) == 2 and size[0] >= 0 and size[1] >= 0:  # the common case
            return self._take(size[0] * size[1], where).reshape(self._lead + size)
        shape = _shape(size)
        if min(shape, default=0) < 0:
            raise ValueError(f"negative dimensions are not allowed (size {size!r})")
        return self._take(math.prod(shape), where).reshape((self.runs, *shape))

    def integers(self, high: int, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """Integers in [0, high): floor(high u) (uniform up to the 2^-53 grain of u), by truncation (high u
        is never negative)."""
        return (self.random(size, where) * high).astype(np.int64)

    def uniform(self, low: Any, high: Any, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """``low + (high - low) u``, numpy's formula for ``uniform``; ``low`` and ``high`` broadcast against
        the ``(R, *size)`` result (per-run bounds as ``(R, 1, ...)`` arrays)."""
        return low + (np.asarray(high) - low) * self.random(size, where)

    def standard_normal(self, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """Standard normal by the inverse CDF at the midpoint of u's 2^-53 cell (finite: |z| < 8.3)."""
        z = ndtri(self.random(size, where) + 2.0**-54)
        return z if where is None else np.where(_expand(where, z.ndim), z, 0.0)

    def normal(self, loc: Any, scale: Any, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """``loc + scale z``, numpy's formula for ``normal``."""
        return loc + scale * self.standard_normal(size, where)

    def standard_cauchy(self, size: Size, where: np.ndarray | None = None) -> np.ndarray:
        """Standard Cauchy, tan(pi (u - 1/2))."""
        c = np.tan(np.pi * (self.random(size, where) - 0.5))
        return c if where is None else np.where(_expand(where, c.ndim), c, 0.0)

    def run(self, r: int) -> RunStream:
        """Run r's stream alone, with the draws of a ``Generator`` and no runs axis (for a problem's own
        ``sample``)."""
        return RunStream(self, r)


def _expand(where: np.ndarray, ndim: int) -> np.ndarray:
    return np.asarray(where, dtype=bool).reshape((-1,) + (1,) * (ndim - 1))


class RunStream:
    """One run's part of a ``Streams``, without the runs axis (what a problem's own ``sample`` draws from)."""

    def __init__(self, streams: Streams, r: int) -> None:
        self._streams = streams
        self._where = np.arange(streams.runs) == r
        self._r = r

    def random(self, size: Size) -> np.ndarray:
        return self._streams.random(size, self._where)[self._r]

    def uniform(self, low: Any, high: Any, size: Size) -> np.ndarray:
        return low + (np.asarray(high) - low) * self.random(size)

    def integers(self, high: int, size: Size) -> np.ndarray:
        return self._streams.integers(high, size, self._where)[self._r]

    def standard_normal(self, size: Size) -> np.ndarray:
        return self._streams.standard_normal(size, self._where)[self._r]

    def normal(self, loc: Any, scale: Any, size: Size) -> np.ndarray:
        return loc + scale * self.standard_normal(size)
