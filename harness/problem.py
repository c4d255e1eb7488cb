"""The problem protocol: a named, bounded, vectorized objective to minimize."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.errors import HarnessError


def scalar(value: float) -> np.ndarray:
    """``value`` as a read-only 0-d array, for the constants of hot elementwise code: numpy converts a
    Python float operand on every call (~0.2 us here, a quarter of an operation on a population of 30),
    a 0-d array it takes as it is. The arithmetic, and so every result, is the same."""
    a = np.array(value, dtype=float)
    a.flags.writeable = False
    return a


class Tiled:
    """A constant row repeated to the shape last asked for: numpy's binary operations run two to three times
    faster against an operand of their own shape than against a broadcast row or a scalar (the same values,
    so the same bits)."""

    def __init__(self, row: np.ndarray) -> None:
        self.row = row
        self._last = row

    def of(self, shape: tuple[int, ...]) -> np.ndarray:
        last = self._last  # read once: what is returned has the shape asked for, whoever else asks
        if last.shape != shape:
            last = np.ascontiguousarray(np.broadcast_to(self.row, shape))
            last.flags.writeable = False
            self._last = last
        return last


class Problem:
    """Base class for problems.

    Subclasses call ``super().__init__`` and implement ``_evaluate(X)`` for a validated ``(n, dim)`` float
    array. ``evaluate`` is deterministic and vectorized over rows. ``f_opt`` is the known optimum value, or
    ``None`` where none is known (then results are reported as raw values, not errors).
    """

    family: str = ""
    tags: tuple[str, ...] = ()
    # Whether ``_evaluate`` takes (R, n, dim) stacks of runs, each run's rows computed exactly as alone;
    # otherwise the evaluator hands it one run's (n, dim) rows at a time.
    stacks: bool = False

    def __init__(self, name: str, dim: int, lower: Any, upper: Any, f_opt: float | None = None) -> None:
        self.name = name
        self.dim = int(dim)
        self.lower = np.broadcast_to(np.asarray(lower, dtype=float), (self.dim,)).copy()
        self.upper = np.broadcast_to(np.asarray(upper, dtype=float), (self.dim,)).copy()
        self.lower.flags.writeable = False
        self.upper.flags.writeable = False
        if not np.all(self.lower < self.upper):
            raise HarnessError(f"problem {name!r}: every lower bound must be below its upper bound")
        self.f_opt = None if f_opt is None else float(f_opt)

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objective values of the rows of ``X`` (shape ``(n, dim)``, or ``(R, n, dim)`` for a problem that
        ``stacks``), as an ``(n,)`` (``(R, n)``) float array."""
        X = np.asarray(X, dtype=float)
        if X.ndim not in ((2, 3) if self.stacks else (2,)) or X.shape[-1] != self.dim:
            raise HarnessError(
                f"{self.name}: evaluate expects an array of shape (n, {self.dim}), got shape {X.shape}"
            )
        return np.asarray(self._evaluate(X), dtype=float).reshape(X.shape[:-1])

    def _evaluate(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def evaluate_feasibility(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Values and, for a problem that knows it, which rows are feasible (``None``: not tracked).

        The evaluator calls this to record the first evaluation at which the best-so-far became feasible.
        """
        return self.evaluate(X), None

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """An initial population of ``n`` points: uniform in the box unless a problem knows better."""
        # lower + span * U is numpy's own formula for uniform(lower, upper), without its slow broadcasting.
        return self.lower + (self.upper - self.lower) * rng.random((n, self.dim))

    def data_files(self) -> list[str]:
        """Paths of the data files this problem read (for the reproducibility report's checksums)."""
        return []

    def metrics(self, x: np.ndarray) -> dict[str, Any] | None:
        """Problem-specific metrics of a run's best point, stored with the run (``None``: nothing to add)."""
        return None

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name} dim={self.dim}>"


@dataclass(frozen=True)
class Protocol:
    """A suite's official protocol: runs per cell, the dimensions, and the budget at each dimension
    (``budget_per_dim`` x D, or a fixed number per dimension in ``budgets``)."""

    runs: int
    dims: tuple[int, ...]
    budget_per_dim: int | None = None
    budgets: tuple[tuple[int, int], ...] = ()
    score_weights: tuple[tuple[int, float], ...] = ()  # (dim, weight) of the suite's official score, if any

    def budget(self, dim: int) -> int:
        """The official number of evaluations at ``dim``."""
        fixed = dict(self.budgets)
        if dim in fixed:
            return fixed[dim]
        if self.budget_per_dim is None:
            raise HarnessError(f"the protocol sets no budget at dimension {dim} (dimensions: {self.dims})")
        return self.budget_per_dim * dim


@dataclass(frozen=True)
class ProblemEntry:
    """What a ``harness.problems`` entry point offers: one named problem and how to build it.

    ``dims`` lists the dimensions offered (``None``: any positive dimension); ``default_dim`` is used when
    no dimension is asked for (``None``: a dimension is required). A problem of a benchmark suite describes
    itself, so that reports group and caption by these fields and never parse a name: ``suite`` (for
    example "CEC 2017"), its official ``number`` in the suite, its ``group`` (for example "unimodal"),
    ``f_opt`` (the known optimum value, ``None`` where none is known) and the suite's ``protocol``.
    ``tags`` holds "suite" for a member of the suite's standard set (CEC 2017's F2 is not).
    """

    name: str
    make: Callable[[int], Problem]
    dims: tuple[int, ...] | None = None
    default_dim: int | None = None
    description: str = ""
    family: str = ""
    tags: tuple[str, ...] = field(default_factory=tuple)
    suite: str = ""
    number: int | None = None
    group: str = ""
    f_opt: float | None = None
    protocol: Protocol | None = None
