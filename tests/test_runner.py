"""Sweeps: reproducible on any executor, resumable after SIGKILL, failures recorded and survived."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import SLOW, harness_cli, results, wait_for_rows, write_spec

import harness
from harness import spec
from harness.runner import run_one, sweep
from harness.store import TIMING_COLUMNS, Store, export

SPEC = """
name = "reproduce"
runs = 3
master_seed = 7
budget = 1500
dims = [3, 6]
problems = ["classic-sphere", "classic-rastrigin"]

[[optimizers]]
name = "random-search"

[[optimizers]]
name = "random-search"
label = "rs-7"
params = { pop_size = 7 }
"""


def test_same_spec_on_every_executor_and_worker_count_gives_identical_results(tmp_path):
    exp = spec.parse(SPEC)
    frames = []
    for executor, workers in [("serial", None), ("serial", None), ("process", 1), ("process", 2)]:
        path = tmp_path / f"{executor}-{workers}-{len(frames)}.db"
        summary = sweep(exp, path, executor_kind=executor, workers=workers, progress=False)
        assert summary.completed == summary.planned == 24 and summary.failed == 0
        frames.append(results(path))
    for other in frames[1:]:
        pd.testing.assert_frame_equal(frames[0], other)
    df = frames[0]
    assert (df["evaluations"] == 1500).all() and (df["status"] == "ok").all()
    assert df["digest"].is_unique and df["best_x"].map(len).isin([3, 6]).all()


def test_exports_are_identical_and_complete(tmp_path):
    exp = spec.parse(SPEC)
    outs = []
    for i in range(2):
        path = tmp_path / f"s{i}.db"
        sweep(exp, path, executor_kind="serial", progress=False)
        with Store(path) as store:
            outs.append(
                (
                    export(store, tmp_path / f"s{i}.csv", "csv"),
                    export(store, tmp_path / f"s{i}.parquet", "parquet"),
                )
            )
    for k, reader in enumerate((pd.read_csv, pd.read_parquet)):
        a, b = (reader(o[k]).drop(columns=TIMING_COLUMNS) for o in outs)
        pd.testing.assert_frame_equal(a, b)
        assert len(a) == 24
    parquet = pd.read_parquet(outs[0][1])
    assert len(parquet["curve"].iloc[0]) == 100 and len(parquet["checkpoints"].iloc[0]) == 14


def test_rerunning_a_finished_sweep_computes_nothing(tmp_path):
    exp = spec.parse(SPEC)
    sweep(exp, tmp_path / "a.db", executor_kind="serial", progress=False)
    again = sweep(exp, tmp_path / "a.db", executor_kind="serial", progress=False)
    assert again.skipped == 24 and again.completed == 0


def test_seed_comes_from_the_key_not_from_order():
    keys = spec.parse(SPEC).plan()
    forward = [run_one(k)["best_value"] for k in keys[:4]]
    backward = [run_one(k)["best_value"] for k in reversed(keys[:4])][::-1]
    assert forward == backward
    assert len(set(forward)) == 4


def test_failing_runs_are_recorded_and_the_sweep_goes_on(plugin, tmp_path):
    text = SPEC.replace(
        '[[optimizers]]\nname = "random-search"\nlabel',
        '[[optimizers]]\nname = "toy-raiser"\n\n[[optimizers]]\nname = "toy-bad-shape"\n\n'
        '[[optimizers]]\nname = "random-search"\nlabel',
    )
    summary = sweep(spec.parse(text), tmp_path / "f.db", executor_kind="process", workers=2, progress=False)
    df = results(tmp_path / "f.db")
    assert summary.planned == len(df) == 48 and summary.failed == 24
    raised = df[df["optimizer"] == "toy-raiser"]
    assert (raised["status"] == "failed").all()
    assert raised["message"].eq("RuntimeError: the plugin broke on purpose").all()
    assert (raised["evaluations"] == 8).all()  # what it computed before failing is kept
    shaped = df[df["optimizer"] == "toy-bad-shape"]
    assert shaped["message"].str.contains(r"expected an array of shape \(n, \d\)").all()
    assert (df[df["optimizer"] == "random-search"]["status"] == "ok").all()


def test_retry_failed_runs_only_the_failed_ones(plugin, tmp_path):
    path = tmp_path / "r.db"
    text = SPEC.replace('name = "random-search"\nlabel = "rs-7"', 'name = "toy-raiser"\nlabel = "rs-7"')
    text = text.replace("params = { pop_size = 7 }", "")
    exp = spec.parse(text)
    first = sweep(exp, path, executor_kind="serial", progress=False)
    assert first.failed == 12
    again = sweep(exp, path, executor_kind="serial", retry_failed=True, progress=False)
    assert again.skipped == 12 and again.completed == 12 and again.failed == 12


def test_run_once_public_api():
    r = harness.run_once("random-search", "classic-sphere", 300, seed=3, pop_size=10)
    assert r.status == "ok" and r.evaluations == 300 and r.error > 0
    again = harness.run_once("random-search", "classic-sphere", 300, 3, pop_size=10)
    assert again.best_value == r.best_value and again.outcome.curve == r.outcome.curve
    np.testing.assert_array_equal(again.outcome.best_x, r.outcome.best_x)
    other = harness.run_once("random-search", "classic-sphere", 300, 4, pop_size=10)
    assert other.best_value != r.best_value
    with pytest.raises(harness.HarnessError, match="has no parameter 'popsize'"):
        harness.run_once("random-search", "classic-sphere", 300, 3, popsize=10)
    with pytest.raises(harness.HarnessError, match="budget must be a positive number of evaluations, got -1"):
        harness.run_once("random-search", "classic-sphere", -1, 3)


@pytest.mark.parametrize("executor", ["serial", "process", "dask"])
def test_sigkill_and_resume_loses_nothing_and_repeats_nothing(plugin, slow_serial, tmp_path, executor):
    path = write_spec(tmp_path / "slow.toml", SLOW)
    db = tmp_path / "killed.db"
    args = [
        sys.executable,
        "-m",
        "harness",
        "run",
        str(path),
        "--store",
        str(db),
        "--executor",
        executor,
        "--workers",
        "2",
        "--quiet",
    ]
    proc = subprocess.Popen(
        args, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        wait_for_rows(db, 8, proc)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    kept = results(db)
    assert 8 <= len(kept) < 40
    out = harness_cli(
        "run", str(path), "--store", str(db), "--executor", executor, "--workers", "2", "--quiet"
    )
    assert out.returncode == 0, out.stderr
    assert f"{len(kept)} already stored, {40 - len(kept)} computed" in out.stdout
    resumed = results(db)
    pd.testing.assert_frame_equal(resumed, slow_serial)
    # the runs that survived the kill were not computed again
    survivors = resumed.set_index("digest").loc[kept["digest"]]
    pd.testing.assert_frame_equal(survivors.reset_index(), kept.reset_index(drop=True), check_like=True)


def test_ctrl_c_stops_cleanly_and_keeps_finished_runs(plugin, tmp_path):
    path = write_spec(tmp_path / "slow.toml", SLOW)
    db = tmp_path / "int.db"
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "run", str(path), "--store", str(db), "--workers", "2", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        # A shell without job control starts background commands with SIGINT ignored, and Python then
        # keeps ignoring it: the sweep gets Ctrl-C as a terminal would deliver it to a foreground job.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    wait_for_rows(db, 4, proc)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "run the same command again to resume" in err and "Traceback" not in err
    with Store(db) as store:
        assert 4 <= store.count() < 40
        assert store.sweeps()["status"].iloc[-1] == "interrupted"


def test_a_second_sweep_on_a_held_store_stops_naming_the_holder_and_a_killed_holder_blocks_nothing(
    plugin, tmp_path
):
    path = write_spec(tmp_path / "slow.toml", SLOW)
    db = tmp_path / "held.db"
    args = [sys.executable, "-m", "harness", "run", str(path), "--store", str(db), "--executor", "serial"]
    holder = subprocess.Popen([*args, "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_for_rows(db, 2, holder)
        # Stopped, the holder keeps its lock however long the second command takes to start under load.
        holder.send_signal(signal.SIGSTOP)
        out = harness_cli("run", str(path), "--store", str(db), "--executor", "serial", "--quiet")
        assert out.returncode == 2
        line = out.stderr.strip()
        assert len(line.splitlines()) == 1 and "is in use by another sweep" in line
        assert f"pid {holder.pid}" in line and "host " in line and "started 20" in line
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    kept = results(db)
    out = harness_cli("run", str(path), "--store", str(db), "--executor", "serial", "--quiet")
    assert out.returncode == 0, out.stderr
    assert f"{len(kept)} already stored, {40 - len(kept)} computed" in out.stdout


PLUGIN_V1 = '''
import numpy as np


def climber(problem, rng, *, pop_size=6):
    """A hill climber whose code the test edits."""
    x = problem.sample(rng, pop_size)
    while True:
        yield np.clip(x + 0.1 * rng.standard_normal(x.shape), problem.lower, problem.upper)
'''


def test_runs_of_changed_code_are_never_served_as_current(tmp_path, monkeypatch):
    root = tmp_path / "plug"
    (root / "editme").mkdir(parents=True)
    (root / "editme" / "__init__.py").write_text(PLUGIN_V1)
    info = root / "editme-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: editme\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[harness.optimizers]\nclimber = editme:climber\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]))
    text = SPEC.replace(
        'name = "random-search"\nlabel = "rs-7"\nparams = { pop_size = 7 }', 'name = "climber"'
    )
    path = write_spec(tmp_path / "s.toml", text)
    db = tmp_path / "s.db"
    run = ["run", str(path), "--store", str(db), "--executor", "serial", "--quiet"]
    assert harness_cli(*run).returncode == 0
    first = results(db)
    assert first["code"].map(lambda c: c["optimizer"]["dist"]).eq("editme").sum() == 12
    assert first["code"].map(lambda c: c["problem"]["dist"]).eq("metaheuristic-harness").all()
    # the optimizer's code changes: its stored runs are stale, the others are not
    (root / "editme" / "__init__.py").write_text(PLUGIN_V1.replace("0.1 *", "0.2 *"))
    out = harness_cli(*run)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert "stored runs of climber (12) came from other code" in out.stderr
    assert "--rerun climber" in out.stderr and "--keep-stale" in out.stderr
    out = harness_cli(*run, "--keep-stale")
    assert out.returncode == 0 and "24 already stored, 0 computed" in out.stdout
    with Store(db) as store:
        assert json.loads(store.sweeps()["stale_kept"].iloc[-1]) == {"climber": 12}
    out = harness_cli(*run, "--rerun", "climber")
    assert out.returncode == 0 and "12 already stored, 12 computed" in out.stdout, out.stderr
    rerun = results(db)
    mine = rerun["optimizer"] == "climber"
    assert not rerun[mine]["best_value"].equals(first[first["optimizer"] == "climber"]["best_value"])
    pd.testing.assert_frame_equal(rerun[~mine], first[first["optimizer"] != "climber"])
    assert harness_cli(*run).returncode == 0  # current again
    out = harness_cli(*run, "--rerun", "nobody")
    assert out.returncode == 2 and "--rerun: no label 'nobody' in this spec" in out.stderr


def test_a_change_to_the_harness_modules_every_run_passes_through_makes_stored_runs_stale(
    tmp_path, monkeypatch
):
    from harness import registry
    from harness.runner import stale_runs

    exp = spec.parse(SPEC)
    path = tmp_path / "s.db"
    sweep(exp, path, executor_kind="serial", progress=False)
    with Store(path) as store:
        assert stale_runs(exp.plan(), store, (), False, path) == set()
        # as if harness/streams.py (the lockstep runs' random numbers) had been edited since
        monkeypatch.setattr(registry, "harness_code", lambda: {"source": "0" * 16})
        with pytest.raises(harness.HarnessError, match="came from other code than this"):
            stale_runs(exp.plan(), store, (), False, path)


def test_a_sweeps_workers_start_without_pandas():
    """A spawned worker imports the runner and the store; pandas (half of that start-up) stays out of it."""
    code = "import sys, harness.runner, harness.store; assert 'pandas' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
