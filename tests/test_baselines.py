"""The seven baseline optimizers: conformance under both profiles, the spec's invariants, and quality."""

from __future__ import annotations

import numpy as np
import pytest

import harness
from algorithms import gwo, sma
from harness import Evaluator, HarnessError, Problem
from harness.streams import Streams, is_lockstep
from harness.testing import check_optimizer

BASELINES = ["de", "pso", "gwo", "woa", "sca", "ssa", "sma"]


@pytest.mark.parametrize("name", BASELINES)
def test_mealpy_profile_conforms_too(name):
    check_optimizer(name, profile="mealpy")


def test_unknown_profile_and_switch_values_are_clear_errors():
    with pytest.raises(
        HarnessError, match="'de': parameter 'profile' must be one of 'ref', 'mealpy', got 'matlab'"
    ):
        harness.run_once("de", "classic-sphere", 100, 0, profile="matlab")
    with pytest.raises(
        HarnessError, match="'leaders' must be one of 'code', 'top3', 'top3_current', got 'best3'"
    ):
        harness.run_once("gwo", "classic-sphere", 100, 0, leaders="best3")
    # a generator called directly (not through the registry) still checks its switches when it starts
    r = harness.run_once(harness.get_optimizer("gwo").function, "classic-sphere", 100, 0, leaders="best3")
    assert r.status == "failed" and "leaders must be one of 'code', 'top3', 'top3_current'" in r.message
    r = harness.run_once("de", "classic-sphere", 100, 0, pop_size=3)
    assert "de needs pop_size >= 4, got 3" in r.message


def test_paper_defaults():
    p = {n: harness.get_optimizer(n).params for n in BASELINES}
    assert (p["de"]["F"], p["de"]["CR"]) == (0.5, 0.5)
    assert (p["pso"]["c1"], p["pso"]["c2"], p["pso"]["w"]) == (2.0, 2.0, 0.4)
    assert p["sca"]["a"] == 2.0 and p["sma"]["z"] == 0.03 and p["woa"]["b"] == 1.0
    assert all(p[n]["pop_size"] == 30 for n in BASELINES)


class Sphere(Problem):
    def __init__(self, dim: int, shift: float = 0.0, bound: float = 100.0) -> None:
        super().__init__(f"sphere-{shift}", dim, -bound, bound, 0.0)
        self.shift = shift

    def _evaluate(self, X):
        return np.sum((X - self.shift) ** 2, axis=1)


def drive(name, problem, budget, seed=0, **params):
    """Run an optimizer alone and return every batch it yielded with the values it received (a lockstep
    optimizer's as one run's)."""
    info = harness.get_optimizer(name)
    lockstep = is_lockstep(info.function)
    ev = Evaluator(problem, budget, lockstep=lockstep)
    batches = []
    rng = np.random.default_rng(seed)
    gen = info.function(ev.view, Streams([rng]) if lockstep else rng, **info.resolve(params))

    def spy():
        x = next(gen)
        while True:
            batches.append(x[0].copy() if lockstep else x.copy())
            f = yield x
            batches[-1] = (batches[-1], f[0].copy() if lockstep else f.copy())
            x = gen.send(f)

    ev.drive(spy())
    return [b for b in batches if isinstance(b, tuple)]


@pytest.mark.parametrize("profile", ["ref", "mealpy"])
def test_de_never_lets_a_target_get_worse(profile):
    # With CR = 0 a trial takes exactly one coordinate (j_rand) from its mutant and the rest from its
    # target, so the targets can be read off the next trials; they must follow the greedy rule.
    hist = drive("de", Sphere(6, 3.0), 3000, CR=0.0, jrand=True, profile=profile)
    X, f = hist[0]
    strict = profile == "mealpy"
    for U, fu in hist[1:]:
        # U was built from the targets after the previous selection
        same = np.isclose(U, X).sum(axis=1)
        assert (same >= 5).all(), "a trial differs from its target in more than the j_rand coordinate"
        accept = fu < f if strict else fu <= f
        X, f = np.where(accept[:, None], U, X), np.where(accept, fu, f)


def test_pso_velocity_is_clamped_to_a_fifth_of_the_range():
    hist = drive("pso", Sphere(5, 10.0), 3000)
    steps = np.abs(np.diff(np.stack([h[0] for h in hist]), axis=0))
    assert steps.max() <= 0.2 * 200 + 1e-9
    assert steps.max() > 0.1 * 200  # the clamp is reached (w = 0.4, c1 = c2 = 2 is unstable without it)


def test_gwo_a_schedule_and_the_reference_leader_rule():
    assert gwo.a_schedule(0, 1000) == 2.0 and gwo.a_schedule(999, 1000) == pytest.approx(2 / 1000)
    scores, idx = gwo.update_leaders(np.array([[5.0, 7.0, 9.0]]), np.array([[4.0, 6.0, 3.0, 8.0]]))
    # 4 replaces alpha (no demotion of 5 to beta), 6 becomes beta, 3 replaces alpha again, 8 becomes delta
    assert scores.tolist() == [[3.0, 6.0, 8.0]] and idx.tolist() == [[2, 1, 3]]


def sequential_leaders(scores, f):
    """The reference code's loop, as written there."""
    scores, idx = scores.copy(), np.full(3, -1)
    for i, fi in enumerate(f):
        if fi < scores[0]:
            scores[0], idx[0] = fi, i
        elif scores[0] < fi < scores[1]:
            scores[1], idx[1] = fi, i
        elif scores[1] < fi < scores[2]:
            scores[2], idx[2] = fi, i
    return scores, idx


def test_gwo_leader_rule_without_the_loop_equals_the_loop_with_ties_and_inf():
    rng = np.random.default_rng(0)
    cases = []
    for _ in range(2000):
        f = rng.integers(0, 6, rng.integers(1, 12)).astype(float)
        f[rng.random(len(f)) < 0.1] = np.inf
        cases.append((np.sort(rng.choice([np.inf, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 3)), f))
    for s0, f in cases:
        scores, idx = gwo.update_leaders(s0[None], f[None])
        expected = sequential_leaders(s0, f)
        assert scores[0].tolist() == expected[0].tolist() and idx[0].tolist() == expected[1].tolist()


def test_ssa_followers_average_with_the_already_moved_predecessor():
    # The chain runs on unclipped positions and the clip comes after it (as in the reference code), so the
    # relation is checked where neither the salp nor its predecessor was clipped.
    problem = Sphere(4, 1.0)
    hist = drive("ssa", problem, 3000)
    checked = 0
    for (X, _), (Xn, _) in zip(hist[:-1], hist[1:], strict=True):
        for i in range(15, 30):
            if (np.abs(Xn[i - 1 : i + 1]) < 100).all():
                np.testing.assert_allclose(Xn[i], (X[i] + Xn[i - 1]) / 2, rtol=1e-12)
                checked += 1
    assert checked > 1000


def test_sma_weights_give_exactly_half_the_population_weight_at_least_one():
    rng = np.random.default_rng(1)
    for n in (30, 31, 10):
        f = rng.permutation(n).astype(float) * 3.7 + 1.0
        W = sma.weights(f, rng, 8)
        assert (W >= 1).all(axis=1).sum() == n // 2
        assert W.min() >= 1 - np.log10(2) - 1e-12 and W.max() <= 1 + np.log10(2) + 1e-12
        W = sma.weights(f, rng, 8, plus=n // 2 + 1)
        assert (W >= 1).all(axis=1).sum() == n // 2 + 1
    assert np.isfinite(sma.weights(np.array([np.inf, 1.0, np.inf, 2.0]), rng, 3)).all()


@pytest.mark.parametrize("z", [0.03, 0.2])
def test_sma_restart_frequency_is_z_and_per_dimension(z):
    rng = np.random.default_rng(2)
    view = Evaluator(Sphere(5), 100).view
    X = rng.uniform(-100, 100, (30, 5))
    f = np.sum(X**2, axis=1)
    W = sma.weights(f, rng, 5)
    total = 0
    for _ in range(2000):
        Xn, restarted = sma.move(view, rng, X, f, W, X[0], f.min(), 0.5, z=z)
        total += restarted.sum()
    n = 2000 * 30
    assert abs(total / n - z) < 4 * np.sqrt(z * (1 - z) / n)
    # per-dimension restarts do not land on the box diagonal (the code's scalar restart does)
    Xn, restarted = sma.move(view, rng, X, f, W, X[0], f.min(), 0.5, z=1.0)
    assert restarted.all() and np.ptp((Xn + 100) / 200, axis=1).min() > 0
    Xd, _ = sma.move(view, rng, X, f, W, X[0], f.min(), 0.5, z=1.0, restart="scalar_diag")
    np.testing.assert_allclose(np.ptp((Xd + 100) / 200, axis=1), 0, atol=1e-12)


def test_sma_mealpy_donors_are_distinct_and_never_i():
    rng = np.random.default_rng(3)
    A, B = sma.draw_donors(rng.random((6, 4000, 2)), 6, "distinct_excl_i")
    rows = np.arange(6)[:, None]
    assert (rows != A).all() and (rows != B).all() and (A != B).all()
    assert set(np.unique(A[0])) == {1, 2, 3, 4, 5}  # uniform over the allowed rows
    counts = np.bincount(B[2], minlength=6)[[0, 1, 3, 4, 5]]
    assert counts.min() > 600


def median_error(name: str, problem: Problem, seeds=range(5), **params) -> float:
    return float(np.median([harness.run_once(name, problem, 20_000, s, **params).error for s in seeds]))


@pytest.fixture(scope="module")
def random_search_error():
    return median_error("random-search", harness.get_problem("classic-sphere", 10))


@pytest.mark.parametrize("profile", ["ref", "mealpy"])
@pytest.mark.parametrize("name", ["de", "pso", "gwo", "ssa", "sma"])
def test_shifted_sphere_beats_random_search_a_thousandfold(name, profile, random_search_error):
    err = median_error(name, harness.get_problem("classic-sphere", 10), profile=profile)
    assert err * 1000 <= random_search_error, (name, profile, err, random_search_error)


@pytest.mark.parametrize("profile", ["ref", "mealpy"])
@pytest.mark.parametrize("name", ["woa", "sca"])
def test_center_biased_optimizers_solve_the_unshifted_sphere_and_beat_random_search(
    name, profile, random_search_error
):
    # WOA and SCA, written as their reference codes, are drawn toward the centre of the box: they reach 0 on
    # the unshifted sphere but only 1e0-1e3 on classic-sphere (shift up to 80). Any broken update fails here.
    assert median_error(name, Sphere(10)) < 1e-8
    err = median_error(name, harness.get_problem("classic-sphere", 10), profile=profile)
    assert err * 5 <= random_search_error, (name, profile, err, random_search_error)
    assert median_error(name, Sphere(10, 10.0), profile=profile) * 30 <= random_search_error


def test_invalid_switch_raises_for_direct_callers():
    with pytest.raises(HarnessError, match="unknown profile"):
        next(harness.get_optimizer("sma").function(Evaluator(Sphere(3), 10).view, None, profile="x"))
