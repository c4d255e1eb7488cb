"""Shared fixtures: a third-party plugin package installed as a bare dist-info on a temporary path, and the
serial sweep of ``SLOW`` that interrupted, killed and resumed sweeps of it are compared with."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

from harness import registry, spec
from harness.runner import sweep
from harness.store import TIMING_COLUMNS, Store

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"

PLUGIN = '''
"""A plugin package as someone else would write it: it only imports the harness's public API."""
import os
import sqlite3
import time

import numpy as np

from harness import Problem, ProblemEntry


def toy(problem, rng, *, pop_size=8, step=0.1):
    """Toy (1+1)-style hill climber from a separate package."""
    width = problem.upper - problem.lower
    x = problem.sample(rng, pop_size)
    f = yield x
    while True:
        y = np.clip(x + step * width * rng.standard_normal(x.shape), problem.lower, problem.upper)
        g = yield y
        better = g < f
        x[better], f[better] = y[better], g[better]


def raiser(problem, rng, *, after=2):
    """Raises inside the optimizer after a few batches."""
    for _ in range(after):
        yield rng.uniform(problem.lower, problem.upper, (4, problem.dim))
    raise RuntimeError("the plugin broke on purpose")


def bad_shape(problem, rng):
    """Yields one coordinate too many."""
    while True:
        yield rng.uniform(-1, 1, (4, problem.dim + 1))


def slow(problem, rng, *, pop_size=10, delay=0.02):
    """Random search that sleeps before each batch (for interruption tests)."""
    while True:
        time.sleep(delay)
        yield rng.uniform(problem.lower, problem.upper, (pop_size, problem.dim))


def suicide(problem, rng, *, when=0.5):
    """Kills its own worker process once the given fraction of the budget is used."""
    while True:
        if problem.progress >= when:
            os.kill(os.getpid(), 9)
        yield rng.uniform(problem.lower, problem.upper, (5, problem.dim))


class Fixed(Problem):
    family = "toy"

    def __init__(self, dim):
        super().__init__("toy-fixed", dim, -1.0, 1.0, f_opt=0.0)

    def _evaluate(self, X):
        return np.abs(X).sum(axis=1)


def problems():
    return [ProblemEntry("toy-fixed", Fixed, dims=(3, 6), description="offered at 3 and 6 only")]
'''

ENTRY_POINTS = """
[harness.optimizers]
toy = toyplug:toy
toy-raiser = toyplug:raiser
toy-bad-shape = toyplug:bad_shape
toy-slow = toyplug:slow
toy-suicide = toyplug:suicide
toy-broken = toyplug_missing:nothing

[harness.problems]
toy = toyplug:problems
"""


@pytest.fixture(scope="session")
def plugin_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory holding the package ``toyplug`` and its dist-info with entry points."""
    root = tmp_path_factory.mktemp("plugin")
    (root / "toyplug").mkdir()
    (root / "toyplug" / "__init__.py").write_text(PLUGIN)
    info = root / "toyplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toyplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(textwrap.dedent(ENTRY_POINTS))
    return root


@pytest.fixture
def plugin(plugin_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The toy plugin on sys.path of this process and of every subprocess it starts."""
    monkeypatch.syspath_prepend(str(plugin_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(plugin_path), os.environ.get("PYTHONPATH", "")]))
    registry.refresh()
    yield plugin_path
    monkeypatch.undo()
    registry.refresh()


def reference_data(name: str) -> pd.DataFrame:
    """A reference file of ``../shared/reference``: a skip where it is missing, a failure in CI (``CI`` set),
    where it must be present."""
    path = SHARED / "reference" / name
    if not path.exists():
        message = f"reference values not found at {path} (they live in ../shared beside the repository)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return pd.read_csv(path)


def harness_cli(*args: str, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run the ``harness`` command line in a subprocess that inherits the environment (PYTHONPATH too)."""
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], capture_output=True, text=True, cwd=cwd, timeout=timeout
    )


def results(path: Path) -> pd.DataFrame:
    """The stored runs without their timing columns (what must be identical between two sweeps)."""
    with Store(path) as store:
        return store.runs().drop(columns=TIMING_COLUMNS)


def write_spec(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


SLOW = """
name = "slow"
runs = 40
budget = 100
dims = [3]
problems = ["classic-sphere"]

[[optimizers]]
name = "toy-slow"
params = { delay = 0.01 }
"""


@pytest.fixture(scope="session")
def slow_serial(plugin_path: Path, tmp_path_factory: pytest.TempPathFactory) -> pd.DataFrame:
    """The stored runs of ``SLOW`` swept serially in this process, computed once for every test that
    compares a sweep of it with a fresh one (each would otherwise sleep through its 40 runs again)."""
    path = tmp_path_factory.mktemp("slow") / "serial.db"
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(plugin_path))
        registry.refresh()
        sweep(spec.parse(SLOW), path, executor_kind="serial", progress=False)
    registry.refresh()
    return results(path)


def wait_for_rows(db, n, proc, timeout=120):
    start = time.time()
    while time.time() - start < timeout:
        if db.exists():
            try:
                with sqlite3.connect(db) as con:
                    if con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] >= n:
                        return
            except sqlite3.OperationalError:
                pass
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        time.sleep(0.05)
    raise AssertionError("timed out waiting for the sweep")
