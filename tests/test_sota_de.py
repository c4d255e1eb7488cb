"""jSO and L-SHADE (their conformance is in tests/test_conformance.py, with every registered optimizer):
LPSR sizes, the memory update and the archive by hand, and quality."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import algorithms.jso
import algorithms.lshade
import harness
from algorithms._common import pick
from algorithms._shade import (
    TERMINAL,
    Archive,
    Memory,
    improvement_weights,
    lehmer_update,
    next_size,
    p_count,
    reduce,
    sample_cr,
    truncated_cauchy,
)
from harness import Evaluator, Problem, spec
from harness.runner import groups, run_group
from harness.streams import Streams


class Sphere(Problem):
    def __init__(self, dim: int) -> None:
        super().__init__("sphere", dim, -100.0, 100.0, 0.0)

    def _evaluate(self, X: np.ndarray) -> np.ndarray:
        return np.sum((X - 10.0) ** 2, axis=1)


def batch_sizes(fn, dim: int, budget: int, generations: int = 10**9) -> list[int]:
    """The sizes of the batches ``fn`` yields until the budget is used (or the first ``generations``)."""
    evaluator = Evaluator(Sphere(dim), budget, lockstep=True)
    gen = fn(evaluator.view, Streams([np.random.default_rng(0)]))
    sizes, X = [], next(gen)
    while True:
        sizes.append(X.shape[1])
        f = evaluator.evaluate(X)
        if evaluator.evaluations >= budget or len(sizes) == generations:
            return sizes
        X = gen.send(f)


def test_authors_defaults():
    jso, lshade = harness.get_optimizer("jso").params, harness.get_optimizer("lshade").params
    assert jso == {
        "pop_size_factor": 25.0,
        "min_pop_size": 4,
        "memory_size": 5,
        "memory_f_init": 0.3,
        "memory_cr_init": 0.8,
        "archive_rate": 1.0,
        "p_best_rate": 0.25,
    }
    assert lshade == {
        "pop_size_factor": 18.0,
        "min_pop_size": 4,
        "memory_size": 5,
        "archive_rate": 1.4,
        "p_best_rate": 0.11,
    }


def test_lpsr_plan_by_hand():
    # N_init = 36, N_min = 4, max_nfe = 64: the plan is 36 - nfe / 2, rounded as C does (34.5 -> 35).
    assert next_size(36, 36, 4, 1, 64) == 36  # 35.5 -> 36: not below N, nobody removed
    assert next_size(36, 36, 4, 3, 64) == 35
    assert next_size(35, 36, 4, 4, 64) == 34
    assert next_size(30, 36, 4, 10, 64) == 30  # plan 31 >= N: unchanged
    assert next_size(6, 36, 4, 63, 64) == 5  # 4.5 -> 5
    assert next_size(6, 36, 4, 64, 64) == 4 and next_size(4, 36, 4, 64, 64) == 4
    assert p_count(10, 0.25) == 3 and p_count(4, 0.11) == 2 and p_count(5, 1.0) == 5


def test_lpsr_batch_sizes_by_hand():
    # L-SHADE, D = 2, budget 1000: N_init = 36; after a generation ending at nfe the plan is
    # round(36 - 32 nfe / 1000): 72 -> 33.696 -> 34, 106 -> 32.608 -> 33, 139 -> 31.552 -> 32, 171 -> 31.
    assert batch_sizes(algorithms.lshade.lshade, 2, 1000)[:6] == [36, 36, 34, 33, 32, 31]
    # jSO, D = 10, budget 100000: N_init = round(sqrt(10) ln(10) 25) = round(182.03) = 182; after nfe 364
    # the plan is round(182 - 178 * 364 / 1e5) = round(181.35) = 181.
    assert batch_sizes(algorithms.jso.jso, 10, 100000, generations=3) == [182, 182, 181]
    # jSO at D = 2: round(sqrt(2) ln(2) 25) = round(24.506) = 25; at D = 1 the formula's 0 becomes N_min.
    assert batch_sizes(algorithms.jso.jso, 2, 30)[0] == 25
    assert batch_sizes(algorithms.jso.jso, 1, 30)[:2] == [4, 4]


def test_lpsr_reaches_the_minimum_and_total_is_exact():
    sizes = batch_sizes(algorithms.lshade.lshade, 2, 3000)
    assert (
        sum(sizes) >= 3000 and sizes[-2] == 4 and all(a >= b for a, b in zip(sizes, sizes[1:], strict=False))
    )


def test_reduction_removes_the_worst_first_index_among_ties():
    X = np.arange(5.0)[None, :, None]
    Xk, fk = reduce(X, np.array([[3.0, 9.0, 1.0, 9.0, 5.0]]), 2)
    assert Xk.ravel().tolist() == [0.0, 2.0] and fk.tolist() == [[3.0, 1.0]]
    # Three runs at once, each reduced on its own.
    f = np.array([[9.0, 1.0, 9.0, 9.0], [np.inf, 1.0, 2.0, 0.0], [1.0, 2.0, 3.0, 4.0]])
    Xk, fk = reduce(np.broadcast_to(X[:, :4], (3, 4, 1)), f, 2)
    assert Xk[..., 0].tolist() == [[1.0, 3.0], [1.0, 3.0], [0.0, 1.0]]
    assert fk.tolist() == [[1.0, 9.0], [1.0, 0.0], [1.0, 2.0]]


def test_memory_update_by_hand():
    s_f, s_cr, delta = np.array([0.5, 1.0]), np.array([0.2, 0.6]), np.array([1.0, 3.0])
    # w = (0.25, 0.75); M_F = (0.25 0.25 + 0.75 1) / (0.25 0.5 + 0.75 1) = 0.8125 / 0.875;
    # M_CR = (0.25 0.04 + 0.75 0.36) / (0.25 0.2 + 0.75 0.6) = 0.28 / 0.5.
    assert improvement_weights(delta) == pytest.approx([0.25, 0.75])
    m_f, m_cr = lehmer_update(0.3, 0.8, s_f, s_cr, delta, average=False)
    assert (m_f, m_cr) == pytest.approx((0.8125 / 0.875, 0.56))
    # jSO: the mean with the slot's old values.
    m_f, m_cr = lehmer_update(0.3, 0.8, s_f, s_cr, delta, average=True)
    assert (m_f, m_cr) == pytest.approx(((0.8125 / 0.875 + 0.3) / 2, (0.56 + 0.8) / 2))


def test_memory_update_is_per_run_over_the_successes_only():
    # Run 0: the successes of the hand case above, among failures (delta 0); run 1: none (kept).
    memory = Memory(2, 2, 0.3, 0.8)
    F = np.array([[0.5, 0.9, 1.0, 0.1], [0.5, 0.5, 0.5, 0.5]])
    CR = np.array([[0.2, 0.7, 0.6, 0.0], [0.5, 0.5, 0.5, 0.5]])
    delta = np.array([[1.0, 0.0, 3.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    memory.update(F, CR, delta, average=False)
    assert memory.f == pytest.approx(np.array([[0.8125 / 0.875, 0.3], [0.3, 0.3]]))
    assert memory.cr == pytest.approx(np.array([[0.56, 0.8], [0.8, 0.8]]))
    assert memory.pos.tolist() == [1, 0]
    memory.update(F[::-1], CR[::-1], delta[::-1], average=True)  # now run 1 succeeds, run 0 does not
    assert memory.pos.tolist() == [1, 1]
    assert memory.f[1].tolist() == pytest.approx([(0.8125 / 0.875 + 0.3) / 2, 0.3])
    assert memory.f[0].tolist() == pytest.approx([0.8125 / 0.875, 0.3])


def test_memory_terminal_value():
    zero = np.zeros(2)
    s_f, delta = np.array([0.5, 0.7]), np.array([2.0, 2.0])
    assert lehmer_update(0.5, 0.5, s_f, zero, delta, average=False)[1] == TERMINAL == -1.0
    # jSO averages the terminal -1 too: (-1 + 0.8) / 2 = -0.1, a negative slot, so CR = 0.
    assert lehmer_update(0.3, 0.8, s_f, zero, delta, average=True)[1] == pytest.approx(-0.1)
    rng = Streams([np.random.default_rng(0)])
    assert (sample_cr(rng, np.array([[-1.0, -0.1]])) == 0).all()
    # The slot is not locked: the next update that reaches it overwrites it (the code, not the paper).
    memory = Memory(1, 1, 0.5, 0.5)
    memory.update(s_f[None], zero[None], delta[None], average=False)
    assert memory.cr[0, 0] == TERMINAL
    memory.update(s_f[None], np.array([[0.4, 0.4]]), delta[None], average=False)
    assert memory.cr[0, 0] == pytest.approx(0.4)


def test_memory_position_and_infinite_improvements():
    memory = Memory(1, 3, 0.5, 0.5)
    one, none = np.array([[0.6]]), np.array([[0.0]])
    memory.update(one, one, one, average=False)
    memory.update(one, one, none, average=False)  # no success: nothing moves
    assert memory.pos.tolist() == [1] and memory.f[0].tolist() == pytest.approx([0.6, 0.5, 0.5])
    memory.update(one, one, one, average=False)
    memory.update(one, one, one, average=False)
    assert memory.pos.tolist() == [0]
    assert improvement_weights(np.array([np.inf, 1.0, np.inf])).tolist() == [0.5, 0.0, 0.5]
    weights = improvement_weights(np.array([[np.inf, 1.0, 0.0], [1.0, 3.0, 0.0]]))
    assert weights.tolist() == [[1.0, 0.0, 0.0], [0.25, 0.75, 0.0]]


class Uniforms:
    """A stand-in for ``Streams`` that hands out given uniforms (R, n)."""

    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)

    def random(self, size):
        assert self.u.shape[1:] == (size,)
        return self.u


def test_archive_fills_then_replaces_by_hand_per_run():
    archive = Archive(2, 5, 1)
    P = np.arange(4.0)[None, :, None] + np.array([[[0.0]], [[10.0]]])  # run 0: 0..3, run 1: 10..13
    beaten = np.array([[True, True, True, False], [False, True, False, False]])
    archive.add(Uniforms(np.zeros((2, 4))), P, beaten)
    assert archive.count.tolist() == [3, 1]
    assert archive.members[0, :3, 0].tolist() == [0.0, 1.0, 2.0] and archive.members[1, 0, 0] == 11.0
    # Run 0 has 2 free slots for its 4 newcomers 20..23: 20 and 21 fill them, 22 and 23 both draw slot
    # floor(0.5 * 5) = 2, the later one stays; run 1 fills 4 slots of its 5 with 30..33.
    P = np.arange(4.0)[None, :, None] + np.array([[[20.0]], [[30.0]]])
    u = [[0.9, 0.9, 0.5, 0.5], [0.0, 0.0, 0.0, 0.0]]
    archive.add(Uniforms(u), P, np.ones((2, 4), dtype=bool))
    assert archive.count.tolist() == [5, 5]
    assert archive.members[0, :, 0].tolist() == [0.0, 1.0, 23.0, 20.0, 21.0]
    assert archive.members[1, :, 0].tolist() == [11.0, 30.0, 31.0, 32.0, 33.0]
    # Full: each newcomer overwrites slot floor(5 u).
    archive.add(Uniforms([[0.0, 0.99, 0.0, 0.0], [0.0, 0.2, 0.0, 0.0]]), P, np.eye(2, 4, dtype=bool))
    assert archive.members[0, :, 0].tolist() == [20.0, 1.0, 23.0, 20.0, 21.0]
    assert archive.members[1, :, 0].tolist() == [11.0, 31.0, 31.0, 32.0, 33.0]
    archive.resize(3)
    assert archive.count.tolist() == [3, 3] and archive.capacity == 3
    archive.resize(1)
    archive.add(Uniforms(np.zeros((2, 4))), P, np.ones((2, 4), dtype=bool))  # capacity 1: nothing new
    assert archive.count.tolist() == [1, 1] and archive.members[:, 0, 0].tolist() == [20.0, 11.0]


def test_pick_is_uniform_over_the_allowed_indices():
    rng = np.random.default_rng(3)
    u = rng.random(60000)
    # r2 of the code: uniform over 0..6 without i = 1 and r1 = 4 (m = 5 allowed).
    c = pick(u, 5, [np.full(u.shape, 1), np.full(u.shape, 4)])
    counts = np.bincount(c, minlength=7)
    assert counts[1] == counts[4] == 0 and set(np.unique(c)) == {0, 2, 3, 5, 6}
    assert stats.chisquare(counts[[0, 2, 3, 5, 6]]).pvalue > 1e-3
    # An excluded index past the range excludes nothing (the p-best draw when x_i is not a p-best).
    assert np.bincount(pick(u, 3, [np.full(u.shape, 5)])).size == 3
    assert pick(np.array([0.0, 0.999999]), 2, [np.array([0, 0])]).tolist() == [1, 2]


@pytest.mark.parametrize("mu", [0.01, 0.3, 0.9, 1.0])
def test_f_is_the_cauchy_truncated_to_positive_values(mu):
    # The code redraws mu + 0.1 tan(pi (rand - 1/2)) while <= 0: the Cauchy conditioned on > 0.
    u = np.random.default_rng(7).random(40000)
    F = truncated_cauchy(np.full(u.shape, mu), u)
    cauchy = stats.cauchy(mu, 0.1)
    above = cauchy.sf(0.0)
    assert (F > 0).all() and np.isfinite(F).all()
    assert stats.kstest(F, lambda x: (cauchy.cdf(x) - cauchy.cdf(0.0)) / above).pvalue > 1e-3
    # The ends: u = 0 is the top of the range (huge, positive), u -> 1 its bottom (small, positive).
    ends = truncated_cauchy(np.full(3, mu), np.array([0.0, 1.0 - 2.0**-53, 1.0 - 2.0**-40]))
    assert (ends > 0).all() and ends[0] > 1e10 and ends[1] < ends[2] < 1e-9


@pytest.mark.parametrize("module, rate", [(algorithms.jso, 1.0), (algorithms.lshade, 1.4)])
def test_archive_stays_within_its_bound_and_shrinks_with_the_population(monkeypatch, module, rate):
    seen = []

    class Watched(Archive):
        def add(self, rng, P, beaten):
            super().add(rng, P, beaten)
            seen.append((int(self.count[0]), self.capacity))

    monkeypatch.setattr(module, "Archive", Watched)
    sizes = batch_sizes(getattr(module, module.__name__.removeprefix("algorithms.")), 5, 4000)
    assert all(n <= cap for n, cap in seen)
    assert seen[0][1] == int(np.floor(sizes[0] * rate + 0.5))  # round(N_init r_arc)
    # The last values sent back are those of the next-to-last batch: its population's int(N r_arc).
    assert seen[-1][1] == int(sizes[-2] * rate) < seen[0][1]
    assert 0 < seen[-1][0] <= seen[-1][1]


@pytest.mark.parametrize("name", ["jso", "lshade"])
@pytest.mark.parametrize("problem", ["cec2017-f1", "classic-sphere"])
def test_beats_random_search_by_far(name, problem):
    p = harness.get_problem(problem, 10)
    ours = max(harness.run_once(name, p, 20000, seed=s).error for s in range(2))
    random = min(harness.run_once("random-search", p, 20000, seed=s).error for s in range(2))
    assert ours < 1e-6 * random


FIELDS = ("best_value", "curve", "checkpoints", "best_x", "evaluations", "status", "message", "stopped")
FIELDS += ("out_of_bounds", "nonfinite", "metrics", "error")


@pytest.mark.parametrize("name", ["jso", "lshade"])
@pytest.mark.parametrize("function", [1, 5, 11, 21, 26])
def test_a_group_of_8_equals_its_runs_alone_on_cec2017(name, function):
    experiment = spec.parse(f"""
name = "group"
runs = 8
budget = 3000
dims = [10]
problems = ["cec2017-f{function}"]
optimizers = ["{name}"]
""")
    plan = experiment.plan()
    alone = [row for g in groups(plan, 1) for row in run_group(g)]
    (group,) = groups(plan, 8)
    together = run_group(group)
    assert len(group) == 8 and all(row["status"] == "ok" for row in together)
    assert [(a["run"], [a[k] for k in FIELDS]) for a in alone] == [
        (b["run"], [b[k] for k in FIELDS]) for b in together
    ]
    assert len({row["best_value"] for row in together}) == 8  # the runs are different runs
