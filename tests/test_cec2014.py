"""CEC 2014 against the organizers' C code (reference values), batch and stack consistency, bad input."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import reference_data

import harness
from harness import HarnessError
from harness.registry import problem_entry
from problems import cec_basic
from problems.cec2014 import CEC2014, FUNCTIONS, dims_with_data


@pytest.fixture(scope="module")
def reference() -> pd.DataFrame:
    return reference_data("cec2014_official_dev.csv")


def test_the_reference_covers_every_function_and_dimension(reference):
    assert set(reference["func"]) == set(range(1, 31))
    assert set(reference["dim"]) == {10, 30, 50, 100}
    assert len(reference) == 30 * 4 * 21


@pytest.mark.parametrize("dim", [10, 30, 50, 100])
@pytest.mark.parametrize("func", range(1, 31))
def test_every_reference_row_to_1e_12_relative(reference, func, dim):
    rows = reference[(reference["func"] == func) & (reference["dim"] == dim)]
    X = np.array([np.array(x.split(), dtype=float) for x in rows["x"]])
    got = harness.get_problem(f"cec2014-f{func}", dim).evaluate(X)
    np.testing.assert_allclose(got, rows["f"].to_numpy(), rtol=1e-12, atol=0)


@pytest.mark.parametrize("func", range(1, 31))
def test_the_optimum_is_at_the_shift(func):
    # F(o) = 100 i everywhere; Schwefel's optimum is 420.9687... only to its 16 digits (1e-11 at D = 100).
    for dim in dims_with_data(func):
        p = CEC2014(func, dim)
        assert p.evaluate(p.shifts[:1])[0] == pytest.approx(100.0 * func, abs=1e-10)


@pytest.mark.parametrize("func", range(1, 31))
def test_batch_equals_rows(func):
    p = harness.get_problem(f"cec2014-f{func}", 10)
    X = np.random.default_rng(func).uniform(-100, 100, (17, 10))
    X[3] = p.shifts[0]  # a row exactly at an optimum (composition weight 1e99)
    batch = p.evaluate(X)
    rows = np.array([p.evaluate(X[i : i + 1])[0] for i in range(len(X))])
    np.testing.assert_allclose(batch, rows, rtol=1e-12, atol=0)


@pytest.mark.parametrize("func", [1, 8, 10, 17, 22, 23, 24, 29, 30])
def test_stacks_of_populations_give_each_population_its_own_values(func):
    p = CEC2014(func, 30)
    X = np.random.default_rng(func).uniform(-100, 100, (3, 7, 30))
    X[1, 2] = p.shifts[0]
    stacked = p.raw(X)
    assert stacked.shape == (3, 7)
    np.testing.assert_allclose(stacked, [p.raw(x) for x in X], rtol=1e-12, atol=0)


def test_bad_inputs():
    p = harness.get_problem("cec2014-f5", 10)
    with pytest.raises(
        HarnessError, match=r"cec2014-f5: evaluate expects an array of shape \(n, 10\), got shape \(10,\)"
    ):
        p.evaluate(np.zeros(10))
    with pytest.raises(HarnessError, match=r"got shape \(2, 30\)"):
        p.evaluate(np.zeros((2, 30)))
    with pytest.raises(
        HarnessError, match=r"problem 'cec2014-f5' has no dimension 7 \(offered: 2, 10, 20, 30, 50, 100\)"
    ):
        harness.get_problem("cec2014-f5", 7)
    with pytest.raises(
        HarnessError, match=r"problem 'cec2014-f17' has no dimension 2 \(offered: 10, 20, 30, 50, 100\)"
    ):
        harness.get_problem("cec2014-f17", 2)
    with pytest.raises(HarnessError, match=r"^cec2014-f29 has no data for dimension 2 \(offered: 10, 20,"):
        CEC2014(29, 2)
    with pytest.raises(HarnessError, match="unknown problem 'cec2014-f31'"):
        harness.get_problem("cec2014-f31", 10)


@pytest.mark.parametrize("func", range(1, 31))
def test_nan_in_gives_nan_out_without_a_crash(func):
    p = harness.get_problem(f"cec2014-f{func}", 10)
    X = np.zeros((3, 10))
    X[1, 4] = np.nan
    with np.errstate(invalid="ignore"):
        f = p.evaluate(X)
    assert np.isnan(f[1]) and np.isfinite(f[[0, 2]]).all()


def test_entries_describe_the_suite():
    groups = {1: "unimodal", 4: "simple multimodal", 16: "simple multimodal", 17: "hybrid", 23: "composition"}
    for number, group in groups.items():
        e = problem_entry(f"cec2014-f{number}")
        assert (e.suite, e.number, e.group, e.f_opt) == ("CEC 2014", number, group, 100.0 * number)
        assert e.protocol.runs == 51 and e.protocol.dims == (10, 30, 50, 100)
        assert e.protocol.budget(30) == 300_000
    assert len(FUNCTIONS) == 30


def test_opfunu_agrees_on_the_simple_functions_only():
    import opfunu

    X = np.random.default_rng(0).uniform(-100, 100, (4, 10))
    for number, agrees in [(1, True), (11, True), (17, False), (23, False)]:
        theirs = getattr(opfunu.cec_based.cec2014, f"F{number}2014")(ndim=10)
        close = np.allclose([theirs.evaluate(x) for x in X], CEC2014(number, 10).evaluate(X), rtol=1e-12)
        assert close == agrees


def test_schwefels_fold_is_fmod_bit_for_bit():
    rng = np.random.default_rng(1)
    multiples = np.arange(1, 5000) * 500.0
    a = np.concatenate(
        [
            rng.uniform(0, 3000, 200_000),
            np.exp(rng.uniform(0, np.log(2.0**43), 100_000)),
            multiples,
            np.nextafter(multiples, 0),
            np.nextafter(multiples, np.inf),
            [np.inf, 1e300],
        ]
    )

    def fold(a):
        return cec_basic._fold(a, np.maximum(a, 500.0), cec_basic._largest(a))

    with np.errstate(invalid="ignore"):
        expected = np.where(a > 500, 500 - np.fmod(a, 500), a)
        np.testing.assert_array_equal(fold(a), expected)  # the fmod path (a holds inf)
        exact = a < 2.0**43
        np.testing.assert_array_equal(fold(a[exact]), expected[exact])  # the floor path
        assert np.isnan(fold(np.array([np.nan, 600.0]))[0])


def test_blocks_of_rows_change_no_bit():
    z = np.random.default_rng(2).uniform(-0.6, 0.6, (2, 300, 30))
    for blocked, whole in [
        (cec_basic.weierstrass, cec_basic._weierstrass),
        (cec_basic.katsuura, cec_basic._katsuura),
    ]:
        np.testing.assert_array_equal(blocked(z), whole(z))
