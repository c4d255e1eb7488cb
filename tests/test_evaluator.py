"""The evaluator owns the budget: exact counts, truncation, best-so-far, checkpoints, bounds and NaN."""

from __future__ import annotations

import numpy as np
import pytest

from harness import Evaluator, HarnessError, OptimizerError, Problem
from harness.evaluator import CEC_FRACTIONS, CURVE_POINTS, curve_marks, marks


class Line(Problem):
    """f(x) = sum |x|, on [-1, 2]^D, optimum 0 (or a chosen offset)."""

    def __init__(self, dim: int = 2, f_opt: float | None = 0.0) -> None:
        super().__init__("line", dim, -1.0, 2.0, f_opt)

    def _evaluate(self, X: np.ndarray) -> np.ndarray:
        return np.abs(X).sum(axis=1)


def replay(batches):
    """An optimizer that yields the given batches in turn (then repeats the last one)."""

    def gen(problem, rng):
        for b in batches:
            yield np.asarray(b, dtype=float)
        while True:
            yield np.asarray(batches[-1], dtype=float)

    return gen


def drive(batches, budget, problem=None, **kw):
    problem = problem or Line()
    ev = Evaluator(problem, budget, **kw)
    return ev.drive(replay(batches)(ev.view, None))[0]


@pytest.mark.parametrize("budget", [1, 2, 3, 7, 10, 31])
def test_budget_is_exact_and_the_crossing_batch_is_truncated(budget):
    seen = []

    class Counting(Line):
        def _evaluate(self, X):
            seen.append(len(X))
            return super()._evaluate(X)

    o = drive([np.full((3, 2), 0.5)], budget, Counting())
    assert o.evaluations == budget == sum(seen)
    assert seen[-1] == budget - 3 * (len(seen) - 1)  # only what remained of the last batch


def test_best_so_far_and_checkpoints_match_a_brute_force_replay():
    rng = np.random.default_rng(5)
    batches = [rng.uniform(-1, 2, (n, 2)) for n in (7, 3, 11, 5, 13, 2, 9, 17, 4, 30)]
    budget = 97
    o = drive(batches, budget)
    flat = np.concatenate(batches)[:budget]
    values = np.abs(flat).sum(axis=1)
    best = np.minimum.accumulate(values)
    expect_cp = [best[int(np.ceil(c * budget - 1e-9)) - 1] for c in CEC_FRACTIONS]
    np.testing.assert_array_equal(o.checkpoints, expect_cp)
    np.testing.assert_array_equal(o.curve, best[curve_marks(budget) - 1])
    assert len(o.curve) == CURVE_POINTS and len(o.checkpoints) == 14
    assert o.best_value == best[-1]
    np.testing.assert_array_equal(o.best_x, flat[np.argmin(values)])


@pytest.mark.parametrize("target_stop", [False, True])
def test_one_point_batches_take_the_short_way_with_the_same_records(target_stop):
    # A run alone yielding one point a batch takes the evaluator's short way in ``drive``; every count,
    # mark and best must be those of the general way (``evaluate_batch``), with points outside, NaN
    # values and the target stop among them.
    class Poisoned(Line):
        def _evaluate(self, X):
            f = super()._evaluate(X)
            return np.where(np.isclose(f, 0.75), np.nan, f)

    rng = np.random.default_rng(3)
    points = rng.uniform(-1.2, 2.2, (1200, 1, 2))
    points[[5, 170, 400]] = [0.25, 0.5]  # values 0.75, made NaN
    points[1050] = 0.0  # the target
    budget = 1100  # marks every 11 evaluations: most batches fall between two
    alone = drive(list(points), budget, Poisoned(), target_stop=target_stop)
    ev = Evaluator(Poisoned(), budget, target_stop=target_stop)
    for x in points:
        if not ev.finished[0]:
            ev.evaluate_batch(x)
    general = ev.outcome
    for field in ("evaluations", "best_value", "checkpoints", "curve", "out_of_bounds", "nonfinite"):
        assert getattr(alone, field) == getattr(general, field), field
    assert alone.stopped == general.stopped
    np.testing.assert_array_equal(alone.best_x, general.best_x)
    assert general.out_of_bounds > 0 and general.nonfinite == 3
    assert (general.stopped, general.evaluations) == (("target", 1051) if target_stop else ("budget", budget))


def test_marks_are_the_cec_fractions_of_the_budget():
    assert marks(300000, CEC_FRACTIONS).tolist() == [
        3000,
        6000,
        9000,
        15000,
        30000,
        60000,
        90000,
        120000,
        150000,
        180000,
        210000,
        240000,
        270000,
        300000,
    ]
    assert curve_marks(15030)[-1] == 15030 and curve_marks(15030)[0] == 151


def test_out_of_bounds_points_are_clipped_and_counted():
    seen = []

    class Spy(Line):
        def _evaluate(self, X):
            seen.append(X.copy())
            return super()._evaluate(X)

    o = drive([[[5.0, 0.0], [0.0, 0.0], [-9.0, 1.0]]], 3, Spy())
    assert o.out_of_bounds == 2
    np.testing.assert_array_equal(seen[0], [[2.0, 0.0], [0.0, 0.0], [-1.0, 1.0]])


def test_nan_and_inf_values_become_plus_inf_and_are_counted():
    class Poison(Line):
        def _evaluate(self, X):
            f = super()._evaluate(X)
            f[0], f[1] = np.nan, -np.inf
            return f

    received = []

    def opt(problem, rng):
        while True:
            received.append((yield np.zeros((3, 2))))

    ev = Evaluator(Poison(), 9)
    (o,) = ev.drive(opt(ev.view, None))
    assert o.nonfinite == 6
    assert received[0].tolist() == [np.inf, np.inf, 0.0]
    assert o.best_value == 0.0


def test_all_nan_run_reports_infinite_best():
    class AllNaN(Line):
        def _evaluate(self, X):
            return np.full(len(X), np.nan)

    o = drive([np.zeros((4, 2))], 10, AllNaN())
    assert o.best_value == np.inf and o.nonfinite == 10 and o.evaluations == 10


def test_target_stop_fires_below_1e_8_and_fills_the_remaining_marks():
    o = drive([np.full((5, 2), 0.5), np.zeros((5, 2))], 500, target_stop=True)
    assert o.stopped == "target" and o.evaluations == 10
    assert o.checkpoints[0] == 1.0  # evaluation 5, before the zeros
    assert o.checkpoints[1:] == [0.0] * 13 and o.curve[1:] == [0.0] * 99


def test_errors_below_1e_8_count_as_zero_and_need_an_optimum():
    o = drive([np.full((1, 2), 1e-9)], 5, Line(f_opt=0.0))
    assert o.error == 0.0 and o.checkpoints == [0.0] * 14
    o = drive([np.full((1, 2), 0.25)], 5, Line(f_opt=None))
    assert o.error is None and o.checkpoints[-1] == 0.5  # raw values where no optimum is known
    with pytest.raises(HarnessError, match="target stop needs a known optimum"):
        Evaluator(Line(f_opt=None), 5, target_stop=True)


@pytest.mark.parametrize("bad", [0, -5, 2.5, True])
def test_bad_budgets_are_rejected(bad):
    with pytest.raises(HarnessError, match="budget must be a positive number"):
        Evaluator(Line(), bad)


@pytest.mark.parametrize("batch", [np.zeros(2), np.zeros((3, 3)), np.zeros((0, 2)), [[0.0, 0.0]]])
def test_wrong_shapes_are_optimizer_errors(batch):
    def opt(problem, rng):
        while True:
            yield batch

    ev = Evaluator(Line(), 10)
    with pytest.raises(OptimizerError, match=r"expected an array of shape \(n, 2\)"):
        ev.drive(opt(ev.view, None))


def test_an_optimizer_that_stops_early_is_an_error():
    def short(problem, rng):
        yield np.zeros((2, 2))

    ev = Evaluator(Line(), 10)
    with pytest.raises(OptimizerError, match="stopped after 2 of 10 evaluations"):
        ev.drive(short(ev.view, None))


def test_progress_is_the_fraction_of_budget_used():
    seen = []

    def opt(problem, rng):
        while True:
            seen.append(problem.progress)
            yield np.zeros((4, 2))

    ev = Evaluator(Line(), 10)
    ev.drive(opt(ev.view, None))
    assert seen == [0.0, 0.4, 0.8]


def test_problem_evaluate_rejects_wrong_shapes():
    with pytest.raises(HarnessError, match=r"shape \(n, 2\), got shape \(2,\)"):
        Line().evaluate(np.zeros(2))


def test_first_feasible_needs_the_best_so_far_itself_to_become_feasible():
    # After an infeasible best of 1.0, a feasible 6 is not the best-so-far: nothing is recorded until a
    # feasible point beats 1.0 (the fourth evaluation here).
    batches = [[[1.0, 0.0]], [[9.0, 0.0], [6.0, 0.0]], [[0.5, 0.0]]]

    class Feasible(Line):
        def __init__(self):
            super().__init__(dim=2)
            self.lower, self.upper = np.full(2, -1.0), np.full(2, 10.0)

        def evaluate_feasibility(self, X):
            return X[:, 0], X[:, 0] != 1.0

    ev = Evaluator(Feasible(), 4)
    gen = replay(batches)(ev.view, None)
    ev.evaluate_batch(next(gen))
    ev.evaluate_batch(gen.send(None))
    assert ev.outcome.tracks_feasibility and ev.outcome.first_feasible is None
    ev.evaluate_batch(gen.send(None))
    assert ev.outcome.first_feasible == 4 and ev.outcome.best_value == 0.5
