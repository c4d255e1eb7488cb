"""The evaluator: drives an optimizer generator against a problem under an exact evaluation budget.

It is the only place where evaluations are counted. It truncates the batch that crosses the budget to the
evaluations that remain, keeps the best-so-far point, records it at the CEC checkpoints and on a fixed grid
of evaluations, clips (and counts) points outside the bounds, and turns NaN or infinite values into +inf
(and counts them).

It drives R runs of one cell at once: a lockstep optimizer (``harness.streams``) yields ``(R, n, D)`` and
receives ``(R, n)``; a single-run optimizer yields ``(n, D)`` and is driven with R = 1. Every count, the
budget, the best-so-far and the records are per run, so a run's results are those it would have alone.
A lockstep optimizer may yield ``(X, active)`` with an ``(R,)`` mask of the runs that evaluate; rows it
gets back for the others, and for runs already finished, are +inf.
"""

from __future__ import annotations

import math
import time
from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.errors import HarnessError, OptimizerError
from harness.problem import Problem, Tiled, scalar

CEC_FRACTIONS = (0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
CURVE_POINTS = 100
ZERO_ERROR = 1e-8  # the CEC rule: errors below this count as 0, and the target stop fires below it
FLOAT = np.dtype(np.float64)  # a native float64 array's dtype is this very object


def marks(budget: int, fractions: tuple[float, ...] | np.ndarray) -> np.ndarray:
    """Evaluation counts at which a fraction of the budget has been used (at least 1 each)."""
    return np.maximum(1, np.ceil(np.asarray(fractions) * budget - 1e-9)).astype(np.int64)


def curve_marks(budget: int, points: int = CURVE_POINTS) -> np.ndarray:
    """The fixed evaluation grid of the convergence curve: ``points`` equal steps up to the budget."""
    return marks(budget, np.arange(1, points + 1) / points)


def cec_error(value: float, f_opt: float | None) -> float | None:
    """Value minus optimum, with errors below 1e-8 reported as 0 (``None`` where no optimum is known)."""
    if f_opt is None:
        return None
    err = value - f_opt
    return 0.0 if err < ZERO_ERROR else err


def _finite(values: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Values with NaN and infinities made +inf, and where they were (``None`` where every one is finite).

    v.v is finite unless some value is NaN or infinite (or it overflows; then the exact check finds
    nothing): one BLAS call instead of a reduction over isfinite on every batch."""
    if values.size == 1:  # one value (a batch of one point): a Python float, cheaper than any numpy call
        total = values.item()
    else:
        flat = values.reshape(-1)
        total = flat.dot(flat)
    if math.isfinite(total):
        return values, None
    bad = ~np.isfinite(values)
    return np.where(bad, np.inf, values), bad


def _most(a: np.ndarray) -> Any:
    """a's largest entry as a Python number (for booleans: whether any is true). ``argmax`` is a method in C,
    where ``max`` and ``any`` go through Python around a reduction: several times slower on a group's runs."""
    return a.item(a.argmax())


def _least(a: np.ndarray) -> Any:
    """a's smallest entry as a Python number (for booleans: whether all are true); see ``_most``."""
    return a.item(a.argmin())


def _values_of(values: Any, shape: tuple[int, ...]) -> np.ndarray:
    """An objective's output for rows of the given leading shape as a float array of that shape (the
    output itself when it is one)."""
    if type(values) is not np.ndarray or values.dtype is not FLOAT or values.shape != shape:
        values = np.asarray(values, dtype=float).reshape(shape)
    return values


def _evaluate_stack(problem: Problem, X: np.ndarray, direct: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Values (and feasibility, or None) of an (R, n, D) stack: at once for a problem that ``stacks``,
    else one run's rows at a time; ``direct``: the problem keeps the base class's checking wrappers, and
    is handed the checked rows directly."""
    if problem.stacks and direct:
        return _values_of(problem._evaluate(X), X.shape[:-1]), None
    if problem.stacks:
        values, feasible = problem.evaluate_feasibility(X)
        return np.asarray(values, dtype=float), feasible
    if len(X) == 1:
        values, feasible = problem.evaluate_feasibility(X[0])
        return np.asarray(values, dtype=float)[None], None if feasible is None else np.asarray(feasible)[None]
    parts = [problem.evaluate_feasibility(x) for x in X]
    values = np.stack([np.asarray(v, dtype=float) for v, _ in parts])
    return values, None if parts[0][1] is None else np.stack([np.asarray(m) for _, m in parts])


class ProblemView:
    """What an optimizer sees of its problem: the box, the budget and the progress, never ``evaluate``.

    For a lockstep optimizer ``evaluations`` and ``progress`` are ``(R,)`` arrays, one entry per run."""

    def __init__(self, problem: Problem, evaluator: Evaluator, lockstep: bool = False) -> None:
        self._problem = problem
        self._evaluator = evaluator
        self.lockstep = lockstep
        self.runs = evaluator.runs
        self.name = problem.name
        self.dim = problem.dim
        self.lower = problem.lower
        self.upper = problem.upper
        self.budget = evaluator.budget
        cube = (problem.lower == problem.lower[0]).all() and (problem.upper == problem.upper[0]).all()
        # The bounds and their span as 0-d arrays (``scalar``) when every coordinate shares them, else the
        # (dim,) arrays: numpy broadcasts a 0-d array faster than a (dim,) array or a numpy scalar, with
        # the same values.
        lo, hi = problem.lower[0], problem.upper[0]
        self.box = (scalar(lo), scalar(hi)) if cube else (self.lower, self.upper)
        self.span = scalar(hi - lo) if cube else self.upper - self.lower
        self._tiled = Tiled(self.box[0]), Tiled(self.box[1])

    def bounds_like(self, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """The lower and upper bounds repeated to ``shape`` (read-only): numpy's maximum and minimum run
        several times faster between two arrays of one shape than against a broadcast bound, with the same
        values."""
        return self._tiled[0].of(shape), self._tiled[1].of(shape)

    @property
    def evaluations(self) -> Any:
        """Evaluations used so far."""
        used = self._evaluator.evaluations
        return used.copy() if self.lockstep else int(used[0])

    @property
    def progress(self) -> Any:
        """Fraction of the budget used so far, in [0, 1]; schedules read it instead of counting."""
        used = self._evaluator.evaluations
        return used / self.budget if self.lockstep else int(used[0]) / self.budget

    def sample(self, rng: Any, n: int) -> np.ndarray:
        """The problem's initial population of ``n`` points (uniform in the box unless it knows better);
        ``(R, n, D)`` from a ``Streams`` source, each run's from its own generator."""
        if self.lockstep:
            return np.stack([self._problem.sample(rng.run(r), n) for r in range(rng.runs)])
        return self._problem.sample(rng, n)


@dataclass
class Outcome:
    """What one driven run produced (the runner adds the key and the status)."""

    budget: int
    evaluations: int = 0
    best_value: float = math.inf
    best_x: np.ndarray | None = None
    f_opt: float | None = None
    checkpoints: list[float] = field(default_factory=list)
    curve: list[float] = field(default_factory=list)
    out_of_bounds: int = 0
    nonfinite: int = 0
    stopped: str = "budget"
    wall_time: float = 0.0
    tracks_feasibility: bool = False
    first_feasible: int | None = None
    restarts: int = 0  # starts after the first (harness.restarts)

    @property
    def error(self) -> float | None:
        return cec_error(self.best_value, self.f_opt)


class Evaluator:
    """Counts, truncates, clips and records R runs; see the module docstring."""

    def __init__(
        self,
        problem: Problem,
        budget: int,
        *,
        runs: int = 1,
        lockstep: bool = False,
        target_stop: bool = False,
    ) -> None:
        if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 1:
            raise HarnessError(f"budget must be a positive number of evaluations, got {budget!r}")
        if target_stop and problem.f_opt is None:
            raise HarnessError(f"target stop needs a known optimum, and {problem.name!r} has none")
        if runs != 1 and not lockstep:
            raise HarnessError("only a lockstep optimizer computes more than one run at once")
        self.problem = problem
        self.budget = int(budget)
        self.runs = runs
        self.target_stop = target_stop
        self.evaluations = np.zeros(runs, dtype=np.int64)
        self.view = ProblemView(problem, self, lockstep)
        self._marks = np.concatenate([marks(self.budget, CEC_FRACTIONS), curve_marks(self.budget)])
        self._recorded = np.full((runs, len(self._marks)), np.nan)
        # The marks in order, walked by a pointer per run: a batch that hits no mark costs one comparison.
        # Past the last mark stands budget + 1, which no batch reaches.
        self._slots = np.argsort(self._marks, kind="stable")
        self._sorted = np.append(self._marks[self._slots], self.budget + 1)
        self._next_mark = np.full(runs, self._sorted[0])
        self._soonest = int(self._sorted[0])  # the earliest next mark of any run: most batches stop there
        self._next = np.zeros(runs, dtype=np.int64)
        self._lower, self._upper = self.view.box
        self._checked: set[tuple[int, ...]] = set()  # the shapes of batches that passed the check
        # A cube's bounds as Python floats, for the bounds check of every batch.
        self._cube = (self._lower.item(), self._upper.item()) if self._lower.ndim == 0 else None
        self.best = np.full(runs, np.inf)
        self.best_x = np.full((runs, problem.dim), np.nan)
        self.finished = np.zeros(runs, dtype=bool)
        self.stopped = ["budget"] * runs
        self.out_of_bounds = np.zeros(runs, dtype=np.int64)
        self.nonfinite = np.zeros(runs, dtype=np.int64)
        self.restarts = np.zeros(runs, dtype=np.int64)  # counted by harness.restarts
        self.tracks_feasibility = False
        self.first_feasible: list[int | None] = [None] * runs
        self._runs = np.arange(runs)
        self.wall_time = 0.0
        # A problem that keeps the base class's checking wrappers is handed the checked rows directly.
        kind = type(problem)
        self._direct = (
            kind.evaluate is Problem.evaluate and kind.evaluate_feasibility is Problem.evaluate_feasibility
        )

    def _check_batch(self, X: Any) -> np.ndarray:
        if type(X) is np.ndarray and X.shape in self._checked and X.dtype is FLOAT:
            return X  # shaped as a batch that passed: optimizers repeat their few shapes
        dim, R = self.problem.dim, self.runs
        lockstep = self.view.lockstep
        shape = (R, "n", dim) if lockstep else ("n", dim)
        if (
            not isinstance(X, np.ndarray)
            or X.shape[-1:] != (dim,)
            or X.ndim != len(shape)
            or X.shape[-2] < 1
            or (self.view.lockstep and X.shape[0] != R)
        ):
            got = getattr(X, "shape", type(X).__name__)
            expected = "(" + ", ".join(map(str, shape)) + ")"
            raise OptimizerError(f"optimizer yielded {got}; expected an array of shape {expected}, n >= 1")
        X = X.astype(float, copy=False)
        self._checked.add(X.shape)
        return X

    def evaluate_batch(self, X: Any) -> np.ndarray:
        """A single run's batch ``(n, D)``: the values of the rows that fit in the budget, recorded (the
        single-run protocol; tests step generators with it)."""
        return self._one(0, self._check_batch(X))

    def evaluate(self, X: Any, active: Any = None) -> np.ndarray:
        """Check a yielded ``(R, n, D)`` batch, evaluate it and record, per unfinished run, the rows that fit
        in its budget; returns the ``(R, n)`` values (+inf for runs outside ``active``).

        A run whose budget ends inside the batch has its counted rows evaluated on their own, exactly as
        it would alone; the whole batch is evaluated too when some run goes on and needs the values.
        """
        X = self._check_batch(X)
        R, n = X.shape[0], X.shape[1]
        if R == 1 and active is None:  # a run alone: it stops when its budget is used
            return self._one(0, X[0])[None]
        fits = not _most(self.finished) and _most(self.evaluations) + n <= self.budget
        if active is None and fits:
            return self._values(X)  # the common case, without masks
        asked = np.ones(R, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        if asked.shape != (R,):
            raise OptimizerError(f"optimizer yielded a mask of shape {asked.shape}; expected ({R},)")
        if not asked.any():
            return np.full((R, n), np.inf)
        if fits:  # every run goes on: the asked ones record their whole batch
            return self._values(X, asked)
        live = asked & ~self.finished
        short = live & (self.evaluations + n > self.budget)
        whole = live & ~short
        f = self._values(X, asked, whole)
        for r in np.flatnonzero(short):
            self._one(r, X[r])
        return f

    def _one(self, r: int, X: np.ndarray) -> np.ndarray:
        """Evaluate and record run r's rows X (m, D) that fit in its budget, as the run alone does; returns
        their values."""
        start = self.evaluations.item(r)
        if len(X) > self.budget - start:
            X = X[: self.budget - start]
        X, outside = self._clip(X)
        if outside is not None:
            self.out_of_bounds[r] += int(outside.sum())
        if self._direct:
            values, feasible = _values_of(self.problem._evaluate(X), (len(X),)), None
        else:
            values, feasible = self.problem.evaluate_feasibility(X)
            values = np.asarray(values, dtype=float)
        return self._book(r, start, X, values, feasible)

    def _book(
        self, r: int, start: int, X: np.ndarray, values: np.ndarray, feasible: np.ndarray | None
    ) -> np.ndarray:
        """Record run r's evaluated rows X and their values, evaluations start + 1 on; returns the values
        with NaN and infinities made +inf.

        Run r's counters are read as Python numbers (``item``) and a single row is not searched: at one
        point a batch, every numpy call here costs as much as a cheap objective."""
        prior = self.best.item(r)
        values, bad = _finite(values)
        if bad is not None:
            self.nonfinite[r] += int(bad.sum())
        if feasible is not None:
            self._first_feasible(r, values, np.asarray(feasible, dtype=bool))
        i = int(values.argmin()) if len(values) > 1 else 0
        if values.item(i) < prior:
            self.best[r], self.best_x[r] = values.item(i), X[i]
        self.evaluations[r] = end = start + len(values)
        if self._next_mark.item(r) <= end:
            self._mark(np.array([r]), np.array([start]), np.array([prior]), values[None])
        if self.target_stop and self.best.item(r) - self.problem.f_opt < ZERO_ERROR:
            self.finished[r], self.stopped[r] = True, "target"
        elif end >= self.budget:
            self.finished[r] = True
        return values

    def _values(
        self, X: np.ndarray, asked: np.ndarray | None = None, recorded: np.ndarray | None = None
    ) -> np.ndarray:
        """Values of the stack's ``asked`` runs (+inf for the others), points clipped to the box first;
        the whole batch of each ``recorded`` run is recorded (rows of finished runs ride along uncounted).
        ``None``: every run, and every asked run (whole-array steps, the common case)."""
        part = X if asked is None else X[asked]
        owner: Any = slice(None) if asked is None else np.flatnonzero(asked)
        counted = recorded if asked is None or recorded is None else recorded[asked]
        part, outside = self._clip(part)
        if outside is not None:
            self._count(self.out_of_bounds, owner, counted, outside)
        values, feasible = _evaluate_stack(self.problem, part, self._direct)
        values, bad = _finite(values)
        if bad is not None:
            self._count(self.nonfinite, owner, counted, bad)
        if feasible is not None:
            feasible = np.asarray(feasible, dtype=bool)
        if counted is None or counted.all():
            self._record(owner, part, values, feasible)
        elif counted.any():
            self._record(
                owner[counted],
                part[counted],
                values[counted],
                None if feasible is None else feasible[counted],
            )
        if asked is None:
            return values
        f = np.full(X.shape[:2], np.inf)
        f[asked] = values
        return f

    @staticmethod
    def _count(counter: np.ndarray, owner: Any, counted: np.ndarray | None, flags: np.ndarray) -> None:
        if counted is None:
            counter[owner] += flags.sum(axis=-1)
        else:
            counter[owner[counted]] += flags[counted].sum(axis=-1)

    def _inside(self, X: np.ndarray) -> bool:
        """Whether every entry of X is inside the box, decided from the extreme entries alone (NaN is never
        inside)."""
        if self._cube is not None:
            low, high = self._cube
            return X.item(X.argmin()) >= low and X.item(X.argmax()) <= high
        below, above = (X - self._lower).reshape(-1), (self._upper - X).reshape(-1)
        return bool(below[below.argmin()] >= 0 and above[above.argmin()] >= 0)

    def _clip(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """X clipped to the box, and which rows were outside (``None`` when every row was inside)."""
        if self._inside(X):
            return X, None
        clipped = np.minimum(np.maximum(X, self._lower), self._upper)
        return clipped, (clipped != X).any(axis=-1)  # NaN counts as outside

    def _record(self, runs: Any, X: np.ndarray, f: np.ndarray, feasible: np.ndarray | None) -> None:
        """Record the whole batch (X[j], f[j]) of each run runs[j], as ``_one`` does for one run;
        ``runs`` is an index array, or ``slice(None)`` for every run."""
        index = self._runs if isinstance(runs, slice) else runs
        if feasible is not None:
            for j, r in enumerate(index):
                self._first_feasible(r, f[j], feasible[j])
        n = f.shape[1]
        end = self.evaluations[runs] + n
        most = _most(end)
        prior = self.best[runs]
        # The marks first, while ``prior`` (a view for every run) still holds the best before the batch.
        if most >= self._soonest:
            due = np.flatnonzero(self._next_mark[runs] <= end)
            if len(due):
                self._mark(index[due], end[due] - n, prior[due], f[due])
        # Each run's first minimum, read at its flat position: no boolean indexing, which costs several times
        # more on a group's few rows.
        at = f.argmin(axis=1) + np.arange(0, f.size, n)
        lowest = f.reshape(-1).take(at)
        better = lowest < prior
        best, best_x = prior, self.best_x[runs]  # views of every run's entries, else copies written back
        np.copyto(best_x, X.reshape(-1, X.shape[-1]).take(at, axis=0), where=better[:, None])
        np.copyto(best, lowest, where=better)
        if not isinstance(runs, slice):
            self.best[runs], self.best_x[runs] = best, best_x
        self.evaluations[runs] = end
        if self.target_stop:
            for r in index[self.best[runs] - self.problem.f_opt < ZERO_ERROR]:
                self.finished[r], self.stopped[r] = True, "target"
        if most >= self.budget:
            self.finished[index[end >= self.budget]] = True

    def _mark(self, runs: np.ndarray, start: np.ndarray, prior: np.ndarray, f: np.ndarray) -> None:
        """Record the best-so-far of each run runs[j] at the marks inside its batch f[j] (evaluations
        start[j] + 1 on), given its best before the batch, prior[j]. The runs go together, a mark at a
        time (a lockstep group reaches its marks at the same batches)."""
        running = np.minimum.accumulate(f, axis=-1)
        end = start + f.shape[-1]
        k = self._next[runs]
        due = self._sorted[k] <= end
        while due.any():
            j = np.flatnonzero(due)
            kj = k[j]
            at, before = running[j, self._sorted[kj] - start[j] - 1], prior[j]
            self._recorded[runs[j], self._slots[kj]] = np.where(at < before, at, before)  # min(prior, at)
            k[j] += 1
            due = self._sorted[k] <= end
        self._next[runs] = k
        self._next_mark[runs] = self._sorted[k]
        self._soonest = int(self._next_mark.min())

    def _first_feasible(self, r: int, f: np.ndarray, feasible: np.ndarray) -> None:
        """Note the first evaluation at which run r's best-so-far point is a feasible one."""
        self.tracks_feasibility = True
        if self.first_feasible[r] is not None:
            return
        # The best-so-far before each evaluation: the previous best, then the batch's running minimum.
        prior = np.minimum.accumulate(np.concatenate([[self.best[r]], f[:-1]]))
        became = np.flatnonzero((f < prior) & feasible)
        if len(became):
            self.first_feasible[r] = int(self.evaluations[r]) + int(became[0]) + 1

    def _alone(self, gen: Generator[Any, Any, Any], batch: Any) -> Any:
        """Drive a run alone until it finishes or yields a mask; returns the last batch it yielded.

        At one point a batch each step costs about as much as a cheap objective, so the common batch - one
        point inside a cube that ends before the run's next mark (so within its budget), of a problem with
        the base class's checks, its value finite - is recorded here, as ``_book`` records it, with the
        run's count and best kept as Python numbers; ``_one`` takes every other batch."""
        lockstep, evaluations, best, finished = self.view.lockstep, self.evaluations, self.best, self.finished
        evaluate = self.problem._evaluate
        common = self._direct and self._cube is not None  # the conditions known before any batch
        inside = self._inside
        used, last, prior = evaluations.item(0), self._next_mark.item(0) - 1, best.item(0)
        while not isinstance(batch, tuple):
            X = self._check_batch(batch)
            if lockstep:
                X = X[0]
            if common and len(X) == 1 and used < last and inside(X):
                f = _values_of(evaluate(X), (1,))
                value = f.item()
                if math.isfinite(value):
                    used += 1
                    evaluations[0] = used
                    if value < prior:
                        best[0], self.best_x[0], prior = value, X[0], value
                        if self.target_stop and value - self.problem.f_opt < ZERO_ERROR:
                            finished[0], self.stopped[0] = True, "target"
                            break
                    batch = gen.send(f[None] if lockstep else f)
                    continue
                f = self._book(0, used, X, f, None)
            else:
                f = self._one(0, X)
            if finished.item(0):
                break
            used, last, prior = evaluations.item(0), self._next_mark.item(0) - 1, best.item(0)
            batch = gen.send(f[None] if lockstep else f)
        return batch

    def drive(self, gen: Generator[Any, Any, Any]) -> list[Outcome]:
        """Run ``gen`` until every run has used its budget or reached its target; always closes it."""
        t0 = time.perf_counter()
        lockstep = self.view.lockstep
        finished = self.finished
        try:
            batch = next(gen)
            if self.runs == 1:  # a run alone (either protocol), the short way; masks go the long way
                batch = self._alone(gen, batch)
            while not _least(finished):
                if not lockstep:
                    f = self.evaluate_batch(batch)
                elif isinstance(batch, tuple):
                    f = self.evaluate(batch[0], batch[1])
                else:
                    f = self.evaluate(batch)
                if _least(finished):
                    break
                batch = gen.send(f)
        except StopIteration:
            raise OptimizerError(
                f"optimizer stopped after {int(self.evaluations.min())} of {self.budget} evaluations; "
                "an optimizer must keep yielding until the harness stops it"
            ) from None
        finally:
            gen.close()
            self.wall_time = time.perf_counter() - t0
        return self.outcomes

    @property
    def outcomes(self) -> list[Outcome]:
        """Each run's outcome so far (marks past a run's last evaluation hold its final best-so-far)."""
        rec = np.where(
            np.isnan(self._recorded) & (self._marks > self.evaluations[:, None]),
            self.best[:, None],
            self._recorded,
        )
        if self.problem.f_opt is not None:
            rec = rec - self.problem.f_opt
            rec = np.where(rec < ZERO_ERROR, 0.0, rec)
        n_cp = len(CEC_FRACTIONS)
        found = self.best < np.inf
        return [
            Outcome(
                budget=self.budget,
                evaluations=int(self.evaluations[r]),
                best_value=float(self.best[r]),
                best_x=self.best_x[r].copy() if found[r] else None,
                f_opt=self.problem.f_opt,
                checkpoints=rec[r, :n_cp].tolist(),
                curve=rec[r, n_cp:].tolist(),
                out_of_bounds=int(self.out_of_bounds[r]),
                nonfinite=int(self.nonfinite[r]),
                stopped=self.stopped[r],
                wall_time=self.wall_time / self.runs,
                tracks_feasibility=self.tracks_feasibility,
                first_feasible=self.first_feasible[r],
                restarts=int(self.restarts[r]),
            )
            for r in range(self.runs)
        ]

    @property
    def outcome(self) -> Outcome:
        """The outcome of a single run."""
        return self.outcomes[0]
