"""The plugins of the ``external`` extra (pycma, nevergrad) and scipy's solvers: a small CEC 2017 sweep
that gives identical results on the serial, process and Dask executors. Their conformance with their
default parameters is in tests/test_conformance.py, with every other registered optimizer."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import results

from harness import spec
from harness.runner import sweep
from harness.testing import check_optimizer

pytest.importorskip("cma")
pytest.importorskip("nevergrad")
pytest.importorskip("distributed")
# scipy's and nevergrad's arithmetic on the conformance checks' infinite values (overflow, inf - inf)
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

PLUGINS = ["cma-es", "ng-ngopt", "ng-twopointsde", "ng-pso", "ng-cma", "scipy-de", "scipy-nelder-mead"]
SWEEP = f"""
name = "external"
runs = 2
master_seed = 5
budget = 600
dims = [10]
problems = ["cec2017-f5"]
optimizers = {PLUGINS!r}
"""


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    path = tmp_path_factory.mktemp("external") / "serial.db"
    assert sweep(spec.parse(SWEEP), path, executor_kind="serial", progress=False).failed == 0
    return results(path)


@pytest.mark.parametrize("kind", ["serial", "process", "dask"])
def test_plugins_run_a_cec_sweep_with_identical_results_on_every_executor(kind, serial, tmp_path):
    frame = serial
    if kind != "serial":
        summary = sweep(spec.parse(SWEEP), tmp_path / "x.db", executor_kind=kind, workers=2, progress=False)
        assert summary.completed == 14 and summary.failed == 0
        frame = results(tmp_path / "x.db")
    assert set(frame["status"]) == {"ok"} and set(frame["evaluations"]) == {600}
    assert set(frame["label"]) == set(PLUGINS)
    assert (frame["error"] > 0).all()  # real errors, not a default: 600 evaluations do not solve F5
    pd.testing.assert_frame_equal(serial, frame)


def test_cma_es_variants_conform():
    for restarts in ("bipop", "none"):
        assert check_optimizer("cma-es", restarts=restarts)[-1] == "survives NaN and inf fitness"
