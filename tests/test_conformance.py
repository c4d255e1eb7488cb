"""``harness.testing.check_optimizer``: every built-in passes, and each kind of broken optimizer fails."""

from __future__ import annotations

import numpy as np
import pytest

import harness
from harness.testing import check_optimizer


@pytest.mark.parametrize("name", harness.available_optimizers())
def test_every_builtin_optimizer_conforms(name):
    assert "exact budget" in check_optimizer(name)


def escapes(problem, rng, *, pop_size=4):
    while True:
        yield rng.uniform(problem.lower - 1, problem.upper, (pop_size, problem.dim))


def quits(problem, rng, *, pop_size=4):
    for _ in range(3):
        yield rng.uniform(problem.lower, problem.upper, (pop_size, problem.dim))


def empty(problem, rng, *, pop_size=4):
    return
    yield


def ignores_seed(problem, rng, *, pop_size=4):
    fixed = np.random.default_rng(0)
    while True:
        yield fixed.uniform(problem.lower, problem.upper, (pop_size, problem.dim))


def global_state(problem, rng, *, pop_size=4):
    while True:
        yield np.random.uniform(problem.lower, problem.upper, (pop_size, problem.dim))


def hates_nan(problem, rng, *, pop_size=4):
    X = rng.uniform(problem.lower, problem.upper, (pop_size, problem.dim))
    while True:
        f = yield X
        if np.isnan(f).any() or np.isinf(f).any():
            raise ValueError("cannot sort NaN")


def wrong_shape(problem, rng):
    while True:
        yield rng.uniform(0, 1, (problem.dim,))


@pytest.mark.parametrize(
    "fn, message",
    [
        (escapes, "outside the bounds"),
        (empty, "without yielding a batch"),
        (ignores_seed, "different seeds gave identical results"),
        (global_state, "same seed gave different results"),
        (hates_nan, "cannot sort NaN"),
        (wrong_shape, "expected an array of shape"),
    ],
)
def test_broken_optimizers_fail_the_check(fn, message):
    with pytest.raises(AssertionError, match=message):
        check_optimizer(fn)


def test_an_optimizer_that_returns_early_conforms_under_the_restart_rule():
    assert check_optimizer(quits)[-1] == "survives NaN and inf fitness"


def test_the_plugin_optimizer_conforms(plugin):
    check_optimizer("toy")


def test_cli_export(tmp_path):
    from conftest import harness_cli, write_spec

    path = write_spec(
        tmp_path / "e.toml",
        'name = "e"\nbudget = 50\nproblems = ["classic-sphere"]\noptimizers = ["random-search"]\nruns = 2\n',
    )
    db = tmp_path / "e.db"
    assert (
        harness_cli("run", str(path), "--store", str(db), "--executor", "serial", "--quiet").returncode == 0
    )
    out = harness_cli("export", "--store", str(db), "--format", "csv")
    assert out.returncode == 0 and "2 runs ->" in out.stdout and (tmp_path / "e.csv").exists()
    out = harness_cli("export", "--store", str(tmp_path / "nope.db"))
    assert out.returncode == 2 and "no results store" in out.stderr
