"""Multi-drone path planning: the spec's test cases T1-T15 and T17 with its numbers, and bad input."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import BSpline
from threadpoolctl import threadpool_info

import harness
from harness import HarnessError
from problems import uav
from problems.uav import HILLS, KNOTS, UAV, Settings, bspline_basis, terrain, z1

CANON, WAYPOINTS = Settings(), Settings(mode="waypoints")


def ladder(offsets=(-80, -40, 0, 40, 80), z=100.0) -> np.ndarray:
    """The spec's ladder: interior waypoints on the diagonal, offset laterally per drone, at height z."""
    t = np.arange(1, 9) / 9
    n = np.array([-1.0, 1.0]) / math.sqrt(2)
    X = np.zeros((5, 8, 3))
    for m, d in enumerate(offsets):
        X[m, :, :2] = 1000 * t[:, None] + d * n
        X[m, :, 2] = z
    return X


def flat(settings=CANON) -> UAV:
    return UAV("flat", 1, settings, hills=[])


def test_t1_base_terrain():
    assert z1(np.array(0.0), np.array(0.0)) == pytest.approx(1.7, abs=1e-12)
    assert z1(np.array(1000.0), np.array(1000.0)) == pytest.approx(-1.2896003304923, abs=1e-12)


@pytest.mark.parametrize(
    "scenario, expected",
    [
        (1, [505.012, 745.000, 605.000]),
        (2, [405.007, 789.645, 391.094, 505.029, 329.274, 545.813]),
        (3, [436.837, 535.000, 425.015, 325.532, 495.049, 705.006, 395.005, 295.957, 519.684, 357.879]),
    ],
)
def test_t2_combined_terrain(scenario, expected):
    h = np.array(HILLS[scenario], float)
    np.testing.assert_allclose(terrain(h[:, 0], h[:, 1], h), expected, atol=1e-3)
    g = np.linspace(0, 1000, 201)
    gx, gy = np.meshgrid(g, g)
    assert terrain(gx, gy, h).min() >= 0


def test_t3_bspline_basis_against_scipy():
    u = np.linspace(0, 1, 100)
    B = bspline_basis(u)
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-14)
    np.testing.assert_array_equal(B[0], np.eye(10)[0])
    np.testing.assert_array_equal(B[-1], np.eye(10)[-1])
    np.testing.assert_allclose(B, BSpline.design_matrix(u, KNOTS, 3).toarray(), atol=1e-12)
    assert (B[u >= 1 / 7, 0] == 0).all()
    np.testing.assert_allclose(B[1, :4], [0.8025, 0.1902, 0.0072, 0.0001], atol=1e-4)


def test_t4_convex_hull():
    rng = np.random.default_rng(0)
    p = flat()
    X = rng.uniform(0, 1000, (50, 120)).reshape(50, 5, 8, 3)
    X[..., 2] = rng.uniform(10, 950, (50, 5, 8))
    S = np.matmul(p.B, p.waypoints(X.reshape(50, -1)))
    u = np.linspace(0, 1, 100)
    inner = S[:, :, (u >= 1 / 7) & (u <= 6 / 7), 2]
    assert inner.min() >= 10 and inner.max() <= 950


def test_t5_hand_computable_feasible_set_in_a_flat_world():
    p = flat(WAYPOINTS)
    d = p.describe(ladder().ravel())
    a = 1000 * math.sqrt(2) / 9
    ratios = [
        (7 * a + 2 * math.sqrt(a * a + delta**2 + 100**2)) / (1000 * math.sqrt(2))
        for delta in (80, 40, 0, 40, 80)
    ]
    np.testing.assert_allclose(d["per_drone"]["length_ratio"], ratios, rtol=1e-12)
    np.testing.assert_allclose(ratios[:3], [1.064453, 1.047190, 1.041184], atol=1e-6)
    assert d["total"] == pytest.approx(526.446903, abs=1e-6) == 100 * sum(ratios)
    assert all(sum(d["per_drone"][k]) == 0 for k in ("height", "yaw", "pitch", "obstacle", "conflict"))
    assert d["min_separation"] == pytest.approx(40.0, abs=1e-9) and d["success"]


def test_t6_same_set_canonical():
    d = flat().describe(ladder().ravel())
    assert d["total"] == pytest.approx(519.671308, abs=1e-6)
    assert d["success"] and d["verified_success"] and d["feasible_drones"] == 5
    assert d["min_separation"] == pytest.approx(7.899, abs=1e-3)
    assert max(d["per_drone"]["max_yaw_deg"]) == pytest.approx(26.981, abs=1e-3)
    assert max(d["per_drone"]["max_pitch_deg"]) == pytest.approx(32.473, abs=1e-3)


def test_t7_two_drones_at_the_same_point_conflict():
    X = ladder()
    X[1] = X[2]
    for settings, count in ((CANON, 98), (WAYPOINTS, 8)):
        r = flat(settings).analyse(X.reshape(1, -1))
        assert r["n_conflict"][0].tolist() == [0, count, count, 0, 0]
        assert r["terms"][0][4] == pytest.approx(4800.0, abs=1e-9)


def test_five_drones_stacked_on_one_path_conflict():
    X = np.repeat(ladder()[2:3], 5, axis=0)
    r = flat().analyse(X.reshape(1, -1))
    assert r["n_conflict"][0].tolist() == [4 * 98] * 5 and not r["feasible"][0]


def test_t8_height():
    X = ladder()
    X[2, 3, 2] = 5
    for settings, total in ((WAYPOINTS, 630.1925), (CANON, 620.9839)):
        r = flat(settings).analyse(X.reshape(1, -1))
        assert r["n_height"][0].tolist() == [0, 0, 1, 0, 0] and r["terms"][0][1] == 100
        assert r["n_yaw"].sum() + r["n_pitch"].sum() + r["n_obs"].sum() + r["n_conflict"].sum() == 0
        assert r["total"][0] == pytest.approx(total, abs=1e-4)
    X = ladder()
    X[2, 4, 2] = 950.5
    r = flat().analyse(X.reshape(1, -1))
    assert r["n_height"][0][2] == 1 and r["n_pitch"][0][2] == 2


def test_t9_yaw():
    X = ladder()
    X[2, 4, :2] += (-300, 300)
    for settings in (WAYPOINTS, CANON):
        r = flat(settings).analyse(X.reshape(1, -1), full=True)
        assert r["n_yaw"][0].tolist() == [0, 0, 3, 0, 0]
        assert math.degrees(r["yaw"][0].max()) == pytest.approx(139.35, abs=1e-2)
    assert flat(WAYPOINTS).evaluate(X.reshape(1, -1))[0] == pytest.approx(1168.2077, abs=1e-4)


def test_t10_pitch():
    X = ladder()
    X[2, 4, 2] = 300
    for settings, total in ((WAYPOINTS, 940.1945), (CANON, 925.0380)):
        r = flat(settings).analyse(X.reshape(1, -1), full=True)
        assert r["n_pitch"][0].tolist() == [0, 0, 2, 0, 0]
        assert math.degrees(r["pitch"][0].max()) == pytest.approx(51.84, abs=1e-2)
        assert r["total"][0] == pytest.approx(total, abs=1e-4)


def diagonal() -> np.ndarray:
    return ladder((-200, -100, 0, 100, 200), z=300.0).reshape(1, -1)


def test_t11_a_straight_path_through_the_hills_collides():
    r = UAV("u", 1).analyse(diagonal())
    assert r["n_obs"][0].tolist() == [18, 6, 10, 0, 15]
    assert r["n_pitch"][0].tolist() == [2] * 5 and r["n_yaw"][0].tolist() == [2, 0, 0, 0, 2]
    assert r["total"][0] == pytest.approx(4621.0698, abs=1e-4)
    w = UAV("u", 1, WAYPOINTS).analyse(diagonal())
    assert w["n_obs"][0].tolist() == [1, 1, 1, 0, 1] and w["total"][0] == pytest.approx(4647.9036, abs=1e-4)
    assert UAV("u", 2).analyse(diagonal())["n_obs"][0].tolist() == [11, 0, 9, 32, 19]
    assert UAV("u", 3).analyse(diagonal())["n_obs"][0].tolist() == [7, 23, 22, 12, 10]


def test_t12_sampling_catches_a_hill_between_waypoints():
    hill = [(166.67, 166.67, 30, 30, 500)]
    assert UAV("u", 1, CANON, hills=hill).analyse(diagonal())["n_obs"][0].tolist() == [0, 0, 3, 0, 0]
    assert UAV("u", 1, WAYPOINTS, hills=hill).analyse(diagonal())["n_obs"][0].tolist() == [0] * 5


@pytest.mark.parametrize("scenario", [1, 2, 3])
def test_t13_the_literal_start_in_obstacle_adds_exactly_1500(scenario):
    X = np.random.default_rng(scenario).uniform(0, 1000, (8, 120))
    literal = UAV("u", scenario, Settings(start_in_obstacle=True)).evaluate(X)
    np.testing.assert_allclose(literal - UAV("u", scenario).evaluate(X), 1500.0, atol=1e-9)


def test_t14_drone_permutation_invariance_and_the_500_floor():
    rng = np.random.default_rng(4)
    p = harness.get_problem("uav-2")
    X = rng.uniform(0, 1000, (20, 120))
    perm = X.reshape(20, 5, 24)[:, [3, 0, 4, 1, 2]].reshape(20, 120)
    np.testing.assert_allclose(p.evaluate(X), p.evaluate(perm), rtol=1e-12)
    assert (p.evaluate(X) >= 500).all() and p.evaluate(ladder().reshape(1, -1))[0] >= 500


@pytest.mark.parametrize("name", ["uav-1", "uav-3-waypoints", "uav-2-literal"])
def test_t15_batch_equals_rows(name):
    p = harness.get_problem(name)
    X = np.random.default_rng(5).uniform(0, 1000, (30, 120))
    X[0] = ladder().ravel()
    full = p.analyse(X)
    for i in range(30):
        one = p.analyse(X[i : i + 1])
        for k in ("n_height", "n_yaw", "n_pitch", "n_obs", "n_conflict"):
            np.testing.assert_array_equal(one[k][0], full[k][i])
        assert one["total"][0] == pytest.approx(full["total"][i], rel=1e-9)


def on_terrain(p: UAV, x: np.ndarray, drone: int, xy: np.ndarray) -> np.ndarray:
    """x with the drone's interior waypoints all at xy, at the terrain's height there: its middle samples
    lie within a few ulps of the terrain."""
    y = x.reshape(5, 8, 3).copy()
    y[drone] = *xy, terrain(xy[:1], xy[1:], p.hills)[0]
    return y.ravel()


def mixed_runs(p: UAV, R: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """R runs of n rows: uniform rows, paths around the hills, rows at the bounds (some samples on the
    ground), a NaN and an infinite row, and paths on the terrain: in run 1 on a hill top (the whole-array
    z2 decides), in the last run where the base terrain is highest above the hills."""
    X = rng.uniform(0, 1000, (R, n, 120))
    paths = harness.get_problem("uav-1-structured").sample(rng, R * n).reshape(R, n, 120)
    X[:, 1::3] = np.clip(paths[:, 1::3] + rng.normal(0, 1, paths[:, 1::3].shape), 0, 1000)
    X[:, 2::3, ::7], X[:, 2::3, 3::11] = 0.0, 1000.0
    X[0, 0, 5], X[-1, -1, 9] = np.nan, np.inf
    X[1 % R, 0] = on_terrain(p, X[1 % R, 0], 2, p.hills[0, :2])
    g = np.stack(np.meshgrid(*[np.linspace(0, 1000, 101)] * 2)).reshape(2, -1)
    ground = g[:, np.argmax(z1(*g) - uav.z2(*g, p.hills))]
    X[-1, 0] = on_terrain(p, X[-1, 0], 4, ground)
    return X


@pytest.mark.parametrize("name", ["uav-1", "uav-1-waypoints", "uav-1-literal", "uav-1-structured"])
def test_a_stack_of_runs_is_evaluated_exactly_as_each_run_alone(name, monkeypatch):
    p = harness.get_problem(name)
    assert p.stacks
    whole = []  # the shapes of the whole-array z2: a sample within 1e-12 of the hills was found
    z2 = uav.z2
    monkeypatch.setattr(uav, "z2", lambda x, y, hills: whole.append(x.shape) or z2(x, y, hills))
    rng = np.random.default_rng(8)
    for R, n in ((9, 30), (5, 1), (3, 2), (20, 7)):  # chunks that split runs too
        X = mixed_runs(p, R, n, rng)
        whole.clear()
        total, feasible = p.evaluate_feasibility(X)
        assert total.shape == feasible.shape == (R, n)
        assert any(len(s) == 3 for s in whole)
        for r in range(R):
            alone = p.evaluate_feasibility(X[r])
            np.testing.assert_array_equal(total[r], alone[0])
            np.testing.assert_array_equal(feasible[r], alone[1])
        assert np.isnan(total[0, 0]) and np.isnan(total[-1, -1]) and not feasible[0, 0]
        np.testing.assert_array_equal(p.evaluate(X), total)


def test_the_samples_are_those_of_one_product_per_path():
    # sampled's products per row (per block of K basis rows for a longer basis) round as one per path
    p = harness.get_problem("uav-2")
    W = p.waypoints(np.random.default_rng(6).uniform(0, 1000, (7, 120)))
    for basis in (p.B, np.eye(10), p.B_verify, bspline_basis(np.linspace(0, 1, 333))):
        np.testing.assert_array_equal(uav.sampled(basis, W), np.matmul(basis, W).transpose(3, 1, 0, 2))


def test_t17_the_endpoint_exclusion_is_what_keeps_a_feasible_set_feasible():
    p = flat()
    X = ladder().reshape(1, -1)
    assert p.analyse(X, basis=bspline_basis(np.linspace(1 / 99, 98 / 99, 5000)))["n_conflict"].sum() == 0
    near_start = p.analyse(X, basis=bspline_basis(np.linspace(0, 98 / 99, 5000)))["n_conflict"]
    assert near_start.sum() > 0  # drones share the start: u < 1/99 must stay out of the check


def test_registered_variants_and_structured_sampler():
    names = harness.available_problems()
    for s in (1, 2, 3):
        assert {f"uav-{s}", f"uav-{s}-waypoints", f"uav-{s}-literal", f"uav-{s}-structured"} <= set(names)
    p = harness.get_problem("uav-1-structured")
    X = p.sample(np.random.default_rng(0), 30)
    assert X.shape == (30, 120) and X.min() >= 0 and X.max() <= 1000
    np.testing.assert_allclose(p.evaluate(X), harness.get_problem("uav-1").evaluate(X))  # same cost
    pts = X.reshape(30, 5, 8, 3)
    assert (pts[..., 2] >= 20).all()  # z = h sin(pi t) + 20
    with pytest.raises(HarnessError, match="has no dimension 30"):
        harness.get_problem("uav-1", 30)


def test_bad_input():
    p = harness.get_problem("uav-1")
    with pytest.raises(HarnessError, match=r"shape \(n, 120\), got shape \(1, 119\)"):
        p.evaluate(np.zeros((1, 119)))
    X = np.full((2, 120), 500.0)
    X[0, 7] = np.nan
    f = p.evaluate(X)
    assert np.isnan(f[0]) and np.isfinite(f[1])
    r = harness.run_once("random-search", p, 300, 0)
    assert r.status == "ok" and r.metrics["fe_first_feasible"] is None and r.metrics["success"] is False


def test_run_metrics_include_the_first_feasible_evaluation():
    p = flat()

    def near_ladder(problem, rng):
        base = ladder().ravel()
        yield np.vstack([np.full(120, 500.0), np.full(120, 400.0)])
        while True:
            yield np.vstack([base, base + rng.normal(0, 1, 120)])

    r = harness.run_once(near_ladder, p, 10, 0)
    assert r.metrics["fe_first_feasible"] == 3 and r.metrics["success"]
    assert set(r.metrics["per_drone"]) >= {"height", "yaw", "pitch", "obstacle", "conflict", "length"}


KERNEL_PROBE = """
import hashlib, numpy as np, harness
from problems.uav import sampled
h = hashlib.sha1()
rng = np.random.default_rng(3)
for name in ("uav-1", "uav-2-structured", "uav-3", "uav-1-waypoints"):
    p = harness.get_problem(name)
    for X in (rng.uniform(0, 1000, (30, 120)), p.sample(rng, 30), rng.uniform(0, 1000, (1, 120))):
        total, feasible = p.evaluate_feasibility(X)
        h.update(total.tobytes() + feasible.tobytes())
    h.update(repr(p.describe(X[0])).encode())
    h.update(sampled(p.B_verify, p.waypoints(X)).tobytes())  # the verification grid's samples
print(h.hexdigest())
"""
FMA_KERNELS = {"Haswell": {"avx2", "fma"}, "Zen": {"avx2", "fma"}, "SkylakeX": {"avx512f", "fma"}}


def test_uav_values_do_not_depend_on_the_blas_kernel():
    # Repro values are checked on whatever machine CI gets: the paths' matrix products must round alike
    # under every FMA kernel OpenBLAS picks by CPU (one product for the whole population did not: Haswell's
    # and Zen's kernels rounded it otherwise than SkylakeX's, and an odd number of basis rows too). A kernel
    # this CPU cannot run is not forced.
    if not any(i.get("internal_api") == "openblas" for i in threadpool_info()):
        pytest.skip("numpy is not linked to OpenBLAS")
    cpuinfo = Path("/proc/cpuinfo")
    flags = set(cpuinfo.read_text().split()) if cpuinfo.exists() else set()
    kernels = [k for k, needs in FMA_KERNELS.items() if needs <= flags]
    if len(kernels) < 2:
        pytest.skip("fewer than two FMA kernels this CPU can run")

    def digest(kernel: str) -> str:
        env = {**os.environ, "OPENBLAS_CORETYPE": kernel}
        out = subprocess.run([sys.executable, "-c", KERNEL_PROBE], env=env, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.strip()

    digests = {k: digest(k) for k in kernels}
    assert len(set(digests.values())) == 1, digests
