"""Runs in lockstep: a run computed in a group is bit-identical to the same run alone, for every piece
(random streams, problems on stacks, the evaluator's per-run records, every built-in optimizer, sweeps)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import results
from scipy import stats

import harness
from algorithms._common import distinct_others
from harness import registry, spec
from harness.evaluator import Evaluator
from harness.runner import groups, run_group, sweep
from harness.streams import BLOCK, Streams, lockstep

SEEDS = [11, 12, 13, 14]


def draws(streams: Streams, where_pattern: list[np.ndarray | None]) -> list[np.ndarray]:
    """A fixed mix of draws of every kind and size, some of them for a subset of the runs."""
    out = []
    for step, where in enumerate(where_pattern):
        out.append(streams.random((3, 5), where))
        out.append(streams.integers(7, (4,), where).astype(float))
        out.append(streams.standard_normal((2, 3), where))
        out.append(streams.standard_cauchy(5, where))
        out.append(streams.random(BLOCK // 3 if step % 4 == 1 else 2, where))  # forces refills
    return out


def test_each_run_of_a_group_draws_exactly_its_own_generator_s_uniforms_in_order():
    R = len(SEEDS)
    rng = np.random.default_rng(0)
    pattern = [None if k % 3 == 0 else rng.random(R) < 0.5 for k in range(20)]
    streams = Streams([np.random.default_rng(s) for s in SEEDS])
    taken = {r: [] for r in range(R)}
    for where in pattern:
        for size in ((3, 5), 4, BLOCK // 2 + 1):
            u = streams.random(size, where).reshape(R, -1)
            for r in range(R):
                if where is None or where[r]:
                    taken[r].append(u[r])
                else:
                    assert (u[r] == 0).all()
    for r, seed in enumerate(SEEDS):
        mine = np.concatenate(taken[r])
        np.testing.assert_array_equal(mine, np.random.default_rng(seed).random(len(mine)))


def test_a_group_s_draws_equal_each_run_s_draws_alone():
    rng = np.random.default_rng(1)
    pattern = [None if k % 2 else rng.random(len(SEEDS)) < 0.5 for k in range(12)]
    group = draws(Streams([np.random.default_rng(s) for s in SEEDS]), pattern)
    for r, seed in enumerate(SEEDS):
        alone = draws(
            Streams([np.random.default_rng(seed)]), [None if w is None else w[r : r + 1] for w in pattern]
        )
        for g, a in zip(group, alone, strict=True):
            np.testing.assert_array_equal(g[r], a[0])


def test_the_distributions_of_the_draws():
    s = Streams([np.random.default_rng(5)])
    ints = s.integers(6, 60_000)[0]
    assert ints.min() == 0 and ints.max() == 5
    assert stats.chisquare(np.bincount(ints, minlength=6)).pvalue > 1e-4
    assert stats.kstest(s.standard_normal(20_000)[0], "norm").pvalue > 1e-4
    assert stats.kstest(s.standard_cauchy(20_000)[0], "cauchy").pvalue > 1e-4
    z = s.normal(3.0, 2.0, 20_000)[0]
    assert stats.kstest(z, "norm", args=(3.0, 2.0)).pvalue > 1e-4
    assert np.isfinite(s.standard_normal(100_000)).all()


def test_donors_are_distinct_never_the_row_itself_and_uniform_over_ordered_tuples():
    n, k, reps = 5, 3, 6000
    streams = Streams([np.random.default_rng(s) for s in SEEDS])
    counts: dict[tuple[int, ...], int] = {}
    for _ in range(reps):
        r = np.moveaxis(distinct_others(streams.random((n, k))), 0, -1)
        assert r.shape == (len(SEEDS), n, k)
        assert (r != np.arange(n)[:, None]).all()
        assert (
            (r[..., 0] != r[..., 1]).all()
            and (r[..., 0] != r[..., 2]).all()
            and (r[..., 1] != r[..., 2]).all()
        )
        for t in map(tuple, r[:, 1]):  # row 1: ordered triples of {0, 2, 3, 4}
            counts[t] = counts.get(t, 0) + 1
    assert len(counts) == 4 * 3 * 2
    assert stats.chisquare(list(counts.values())).pvalue > 1e-4


STACKED = [f"cec2017-f{i}" for i in range(1, 31)] + [f"cec2014-f{i}" for i in range(1, 31)]
STACKED += [f"cec2022-f{i}" for i in range(1, 13)] + ["uav-1", "uav-2-waypoints", "uav-3-literal"]


@pytest.mark.parametrize("name", STACKED)
def test_a_problem_evaluates_a_stack_of_runs_exactly_as_each_run_alone(name):
    entry = registry.problem_entry(name)
    p = registry.get_problem(name, None if entry.default_dim else 10)
    assert p.stacks
    rng = np.random.default_rng(2)
    for R, n in ((5, 30), (3, 1), (2, 7)):
        X = p.lower + (p.upper - p.lower) * rng.random((R, n, p.dim))
        if hasattr(p, "shifts"):
            X[0, 0] = p.shifts[0]  # an optimum: the composition weights' special case
        stack, feasible = p.evaluate_feasibility(X)
        assert stack.shape == (R, n)
        for r in range(R):
            alone, alone_feasible = p.evaluate_feasibility(X[r])
            np.testing.assert_array_equal(stack[r], alone)
            if feasible is not None:
                np.testing.assert_array_equal(feasible[r], alone_feasible)


def test_a_problem_that_does_not_stack_is_evaluated_one_run_at_a_time():
    p = registry.get_problem("classic-sphere", 3)
    assert not p.stacks
    with pytest.raises(harness.HarnessError, match="expects an array of shape"):
        p.evaluate(np.zeros((2, 3, 3)))
    ev = Evaluator(p, 100, runs=2, lockstep=True)
    X = np.random.default_rng(0).uniform(-5, 5, (2, 4, 3))
    np.testing.assert_array_equal(ev.evaluate(X), np.stack([p.evaluate(X[0]), p.evaluate(X[1])]))


class Bowl(harness.Problem):
    """sum x^2 on [-1, 2]^2 with a chosen optimum value (a target that random points reach now and then)."""

    def __init__(self, f_opt: float) -> None:
        super().__init__("bowl", 2, -1.0, 2.0, f_opt)

    def _evaluate(self, X):
        return (X * X).sum(axis=-1)


@lockstep
def coins(problem, rng):
    """Batches of 4, 3 and 5 points in turn, outside the box now and then; each run evaluates a batch only
    when its own coin says so, so runs use their budgets at different times."""
    while True:
        for n in (4, 3, 5):
            X = rng.uniform(-1.5, 2.5, (n, problem.dim))
            yield X, rng.random(1)[:, 0] < 0.6


def _fields(o):
    return (o.evaluations, o.best_value, o.checkpoints, o.curve, o.stopped, o.out_of_bounds, o.nonfinite)


@pytest.mark.parametrize("budget", [1, 5, 23, 64])
@pytest.mark.parametrize("target", [False, True])
def test_masked_batches_record_each_run_as_alone(budget, target):
    problem = Bowl(0.3 if target else 0.0)
    ev = Evaluator(problem, budget, runs=len(SEEDS), lockstep=True, target_stop=target)
    group = ev.drive(coins(ev.view, Streams([np.random.default_rng(s) for s in SEEDS])))
    for r, seed in enumerate(SEEDS):
        alone = Evaluator(problem, budget, lockstep=True, target_stop=target)
        assert _fields(alone.drive(coins(alone.view, Streams([np.random.default_rng(seed)])))[0]) == _fields(
            group[r]
        )
    assert all(o.evaluations == budget or o.stopped == "target" for o in group)
    assert sum(o.out_of_bounds for o in group) > 0
    if target and budget == 64:
        assert {o.stopped for o in group} == {"target", "budget"} or len({o.evaluations for o in group}) > 1


ALL_LOCKSTEP = sorted(n for n in registry.available_optimizers() if registry.get_optimizer(n).lockstep)
NATIVE = ["random-search", "de", "pso", "gwo", "woa", "sca", "ssa", "sma", "slsma", "slsma-no-rankde"]
NATIVE += ["slsma-fixed-z", "slsma-no-perturbation", "esma", "co-sma", "sma-agde", "jso", "lshade"]


def test_every_native_optimizer_is_a_lockstep_one():
    assert set(NATIVE) <= set(ALL_LOCKSTEP), sorted(set(NATIVE) - set(ALL_LOCKSTEP))


FIELDS = [
    "best_value",
    "error",
    "curve",
    "checkpoints",
    "best_x",
    "evaluations",
    "stopped",
    "status",
    "message",
]
FIELDS += ["out_of_bounds", "nonfinite", "metrics"]


def _identical(plan, size_a: int, size_b: int) -> None:
    a = [row for g in groups(plan, size_a) for row in run_group(g)]
    b = [row for g in groups(plan, size_b) for row in run_group(g)]
    assert [r["digest"] for r in a] == [r["digest"] for r in b]
    for x, y in zip(a, b, strict=True):
        assert x["status"] == "ok", x["message"]
        assert {k: x[k] for k in FIELDS} == {k: y[k] for k in FIELDS}, (x["label"], x["problem"], x["run"])


@pytest.mark.parametrize("name", ALL_LOCKSTEP)
def test_every_built_in_optimizer_computes_a_run_in_a_group_exactly_as_alone(name):
    exp = spec.parse(f"""
        name = "lockstep"
        runs = 5
        budget = 1234
        dims = [10]
        problems = ["cec2017-f1", "cec2017-f5", "cec2017-f11", "cec2017-f21", "cec2017-f26"]
        optimizers = ["{name}"]
    """)
    _identical(exp.plan(), 1, 4)  # groups of 4 and 1: a truncated group too


def test_a_uav_sweep_in_groups_equals_its_runs_alone():
    exp = spec.parse("""
        name = "lockstep-uav"
        runs = 3
        budget = 400
        problems = ["uav-1"]
        optimizers = ["de", "pso"]
    """)
    _identical(exp.plan(), 1, 3)


def test_the_group_size_of_a_spec_never_changes_a_stored_result(tmp_path):
    text = """
        name = "groups"
        runs = 6
        budget = 3000
        dims = [2]
        target_stop = true
        problems = ["classic-sphere", "classic-rastrigin"]
        optimizers = ["de", "pso", "random-search"]
    """
    frames = []
    for group in (1, 4, 16):
        exp = spec.parse(text + f"\ngroup = {group}\n")
        sweep(exp, tmp_path / f"g{group}.db", executor_kind="serial", progress=False)
        frames.append(results(tmp_path / f"g{group}.db"))
    for other in frames[1:]:
        pd.testing.assert_frame_equal(frames[0], other)
    assert (frames[0]["stopped"] == "target").any()  # the target stop fired in some runs


@lockstep
def fragile(problem, rng, *, pop_size: int = 4):
    """Random search that raises in a run whose own draw falls below 0.2, at its third batch."""
    t = 0
    while True:
        u = rng.random(1)[:, 0]
        if t == 2 and (u < 0.2).any():
            raise ValueError("unlucky draw")
        yield rng.uniform(-1.0, 2.0, (pop_size, problem.dim))
        t += 1


def test_a_group_whose_optimizer_raises_is_computed_again_run_by_run():
    seeds = list(range(12))
    alone = [harness.run_once(fragile, Bowl(0.0), 40, s) for s in seeds]
    statuses = [r.status for r in alone]
    assert "failed" in statuses and "ok" in statuses  # these seeds give both
    together = harness.run_many(fragile, Bowl(0.0), 40, seeds)
    assert [r.status for r in together] == statuses
    for a, b in zip(alone, together, strict=True):
        assert _fields(a.outcome) == _fields(b.outcome) and a.message == b.message
