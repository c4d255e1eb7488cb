"""Dask: bit-identical results with the other executors, dying workers, resumption, a running cluster.

Every cluster here lives on loopback (127.0.0.1) and is stopped by the test that started it.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from contextlib import contextmanager

import pandas as pd
import pytest
from conftest import SLOW, harness_cli, results, wait_for_rows, write_spec

from harness import HarnessError, spec
from harness.executors import executor
from harness.runner import run_one, sweep
from harness.store import Store

pytest.importorskip("distributed")

SPEC = """
name = "dask"
runs = 3
master_seed = 11
budget = 900
dims = [4]
problems = ["classic-sphere", "classic-rastrigin"]

[[optimizers]]
name = "random-search"

[[optimizers]]
name = "random-search"
label = "rs-9"
params = { pop_size = 9 }
"""

# Every worker death costs a worker process started again (and a pool of one per run alone for the process
# executor): two runs of a cell are enough for a group that dies to be computed again run by run.
SUICIDE = """
name = "suicide"
runs = 2
master_seed = 11
budget = 900
dims = [4]
problems = ["classic-sphere"]

[[optimizers]]
name = "random-search"

[[optimizers]]
name = "toy-suicide"
"""


def test_serial_process_and_dask_give_bit_identical_results(tmp_path):
    exp = spec.parse(SPEC)
    frames = {}
    for kind, workers in [("serial", None), ("process", 2), ("dask", 2)]:
        path = tmp_path / f"{kind}.db"
        summary = sweep(exp, path, executor_kind=kind, workers=workers, progress=False)
        assert summary.completed == 12 and summary.failed == 0
        frames[kind] = results(path)
    pd.testing.assert_frame_equal(frames["serial"], frames["process"])
    pd.testing.assert_frame_equal(frames["serial"], frames["dask"])
    with Store(tmp_path / "dask.db") as store:
        manifest = store.sweeps().iloc[-1]
    assert manifest["executor"] == "dask" and manifest["workers"] == 2 and "numpy" in manifest["versions"]


@pytest.mark.parametrize("kind", ["dask", "process"])
def test_a_worker_that_dies_fails_its_run_and_the_sweep_completes(plugin, tmp_path, kind):
    # Through the command line, in a process of its own: this is how sweeps run, and a cluster whose
    # workers are being killed is best kept away from the test process's own threads.
    path = write_spec(tmp_path / "suicide.toml", SUICIDE)
    db = tmp_path / f"{kind}.db"
    args = ["run", str(path), "--store", str(db), "--executor", kind, "--workers", "2", "--quiet"]
    out = harness_cli(*args, timeout=240)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "4 planned, 0 already stored, 4 computed (2 failed)" in out.stdout
    df = results(db)
    dead = df[df["optimizer"] == "toy-suicide"]
    assert (dead["status"] == "failed").all() and dead["message"].str.startswith("worker died").all()
    alive = df[df["optimizer"] == "random-search"]
    assert (alive["status"] == "ok").all() and (alive["evaluations"] == 900).all()
    out = harness_cli(*args, "--retry-failed", timeout=240)
    assert out.returncode == 0 and "4 planned, 2 already stored, 2 computed (2 failed)" in out.stdout
    pd.testing.assert_frame_equal(results(db).query("status == 'ok'"), alive, check_like=True)


# Two more labels of random-search, so that the plan holds 3 of them before toy-suicide.
MORE_SEARCHES = """[[optimizers]]
name = "random-search"
label = "rs-6"
params = { pop_size = 6 }

[[optimizers]]
name = "random-search"
label = "rs-7"
params = { pop_size = 7 }

"""


def test_batches_whose_worker_dies_fail_only_their_culprits(plugin, tmp_path):
    # Run by run (group 1), 20 runs on 2 workers go out in batches of 2 in the plan's order, so that one
    # batch holds the last run of the third random-search and the first of toy-suicide: a dying worker takes
    # a whole batch down, and only the run that kills its worker when alone may fail. (Three random-search
    # labels before toy-suicide put that batch there with 5 runs a label: 8 worker deaths, not 14.)
    text = SUICIDE.replace("runs = 2", "runs = 5\ngroup = 1").replace(
        '[[optimizers]]\nname = "toy-suicide"', MORE_SEARCHES + '[[optimizers]]\nname = "toy-suicide"'
    )
    path = write_spec(tmp_path / "batched.toml", text)
    db = tmp_path / "batched.db"
    out = harness_cli("run", str(path), "--store", str(db), "--executor", "dask", "--workers", "2", "--quiet")
    assert out.returncode == 0, out.stderr[-2000:]
    assert "20 planned, 0 already stored, 20 computed (5 failed)" in out.stdout
    df = results(db)
    assert (
        df.groupby("optimizer")["status"].agg(set)
        == pd.Series({"random-search": {"ok"}, "toy-suicide": {"failed"}})
    ).all()
    alone = write_spec(tmp_path / "alive.toml", text.replace('[[optimizers]]\nname = "toy-suicide"', ""))
    sweep(spec.parse(alone.read_text()), tmp_path / "serial.db", executor_kind="serial", progress=False)
    ok = df[df["status"] == "ok"].sort_values("digest").reset_index(drop=True)
    pd.testing.assert_frame_equal(
        ok, results(tmp_path / "serial.db").sort_values("digest").reset_index(drop=True)
    )


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def cluster_by_hand(port: int):
    """A ``dask scheduler`` and a ``dask worker`` with two processes, started as a user would; yields the
    scheduler's address, the scheduler and the worker (in a process group of its own) once both workers are
    up, and stops whatever is still running on exit."""
    address = f"tcp://127.0.0.1:{port}"
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet
    )
    worker = subprocess.Popen(
        [
            dask,
            "worker",
            address,
            "--nthreads",
            "1",
            "--nworkers",
            "2",
            "--host",
            "127.0.0.1",
            "--no-dashboard",
        ],
        start_new_session=True,
        **quiet,
    )
    try:
        from distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        yield address, scheduler, worker
    finally:
        for p in (worker, scheduler):
            p.terminate()
            p.wait(timeout=30)


def test_a_running_scheduler_and_worker_started_by_hand(tmp_path):
    path = write_spec(tmp_path / "s.toml", SPEC)
    with cluster_by_hand(free_port()) as (address, _, _):
        out = harness_cli(
            "run", str(path), "--store", str(tmp_path / "c.db"), "--executor", "dask", "--scheduler", address,
            "--quiet",
        )  # fmt: skip
    assert out.returncode == 0, out.stderr
    sweep(spec.parse(SPEC), tmp_path / "s.db", executor_kind="serial", progress=False)
    pd.testing.assert_frame_equal(results(tmp_path / "c.db"), results(tmp_path / "s.db"))
    with Store(tmp_path / "c.db") as store:
        assert store.sweeps().iloc[-1]["workers"] == 2


def test_a_lost_scheduler_stops_the_sweep_with_one_line_and_keeps_its_runs(plugin, tmp_path):
    path = write_spec(tmp_path / "slow.toml", SLOW)
    db = tmp_path / "lost.db"
    args = ["run", str(path), "--store", str(db), "--executor", "dask", "--quiet"]
    with cluster_by_hand(free_port()) as (address, scheduler, _):
        proc = subprocess.Popen(
            [sys.executable, "-m", "harness", *args, "--scheduler", address],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        wait_for_rows(db, 4, proc)
        scheduler.kill()
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    assert err.strip().splitlines()[-1].startswith("harness: error: lost the Dask scheduler")
    kept = results(db)
    assert 4 <= len(kept) < 40 and (kept["status"] == "ok").all()
    with Store(db) as store:
        assert store.sweeps()["status"].iloc[-1] == "aborted"
    # a new cluster finishes the sweep: nothing lost, nothing computed twice
    with cluster_by_hand(free_port()) as (address, _, _):
        out = harness_cli(*args, "--scheduler", address)
    assert (
        out.returncode == 0
        and f"40 planned, {len(kept)} already stored, {40 - len(kept)} computed" in out.stdout
    )
    pd.testing.assert_frame_equal(
        results(db).set_index("digest").loc[kept["digest"]].reset_index(), kept, check_like=True
    )


def test_scheduler_needs_the_dask_executor():
    with pytest.raises(HarnessError, match="--scheduler goes with --executor dask"):
        sweep(spec.parse(SPEC), "/tmp/never.db", executor_kind="process", scheduler="tcp://127.0.0.1:1")


def test_a_local_cluster_replaces_workers_whose_nanny_gave_up(plugin, slow_serial):
    # The hang this guards against: a local cluster closes for good the nanny of a worker that is not back
    # in time, and a driver that waits without bound then waits for workers that never come.
    keys = spec.parse(SLOW).plan()
    with executor("dask", 2) as pool:
        rows = pool.results(run_one, keys, lambda key, reason: pytest.fail(f"{key} failed: {reason}"))
        got = [next(rows)]
        for nanny in list(pool.cluster.workers.values()):
            pool.cluster.sync(nanny.close)  # what the cluster did to a worker it took for lost
        got += list(rows)
    assert len(got) == 40 and all(r["status"] == "ok" for r in got)
    serial = dict(zip(slow_serial["digest"], slow_serial["best_value"], strict=True))
    assert {r["digest"]: r["best_value"] for r in got} == serial


LOST_RESULTS = """
import os, signal, sys, time
from harness.executors import executor

with executor("dask", scheduler=sys.argv[1]) as pool:
    pool.FETCH_TIMEOUT = 1.0
    futures = [pool.client.submit(abs, -i, pure=False) for i in range(2)]
    while not all(f.status == "finished" for f in futures):
        time.sleep(0.05)
    os.killpg(int(sys.argv[2]), signal.SIGKILL)  # the finished results go with their workers
    lost = [pool._fetch(f) is None for f in futures]
print(f"lost {sum(lost)} of 2", file=sys.stderr)
"""


def test_results_lost_with_their_workers_leave_no_dask_report_on_stderr(tmp_path):
    # A fetch that times out leaves a Dask task behind that ends in AllExit when the client closes; asyncio
    # reported it whenever the garbage collector found it, at times after the harness's own last line (the
    # error of a sweep that lost its cluster: the orphaned-cluster test below failed so).
    script = tmp_path / "lost.py"
    script.write_text(LOST_RESULTS)
    with cluster_by_hand(free_port()) as (address, _, worker):
        out = subprocess.run(
            [sys.executable, str(script), address, str(worker.pid)],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert out.returncode == 0, out.stderr
    assert out.stderr.strip().splitlines()[-1] == "lost 2 of 2", out.stderr
    assert "AllExit" not in out.stderr


def test_a_cluster_left_without_workers_fails_what_it_cannot_place_and_stops(plugin, slow_serial, tmp_path):
    path = write_spec(tmp_path / "slow.toml", SLOW)
    db = tmp_path / "orphan.db"
    args = ["run", str(path), "--store", str(db), "--executor", "dask", "--quiet"]
    with cluster_by_hand(free_port()) as (address, _, worker):
        proc = subprocess.Popen(
            [sys.executable, "-m", "harness", *args, "--scheduler", address, "--worker-wait", "3"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        wait_for_rows(db, 4, proc)
        os.killpg(worker.pid, signal.SIGKILL)  # the worker and its processes are gone for good
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 2, err
        assert err.strip().splitlines()[-1] == (
            "harness: error: the Dask scheduler has had no worker for 3 s"
        )
    df = results(db)
    assert len(df) == 40
    placed = df[df["status"] == "ok"]
    lost = df[df["status"] == "failed"]
    assert len(placed) >= 4 and len(lost) >= 1
    assert lost["message"].str.startswith("not computed: the Dask scheduler has had no worker for 3 s").all()
    with Store(db) as store:
        assert store.sweeps()["status"].iloc[-1] == "aborted"
    with cluster_by_hand(free_port()) as (address, _, _):
        out = harness_cli(*args, "--scheduler", address, "--retry-failed")
    assert (
        out.returncode == 0 and f"{len(placed)} already stored, {len(lost)} computed (0 failed)" in out.stdout
    )
    pd.testing.assert_frame_equal(results(db), slow_serial)
