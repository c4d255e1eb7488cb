"""Executors: where runs compute. ``serial`` (this process), ``process`` (a pool of spawned worker
processes), ``dask`` (a local Dask cluster, or a running one at ``--scheduler``).

Each executor's ``results(work, items, died, split)`` computes ``work(item)`` for every item and yields
the results in completion order; the caller (the runner) is the only one that stores them. A worker that
dies is never fatal: every item that was in flight with it is computed again alone, in the parts
``split(item)`` gives (a group of runs: run by run), so that only the part that kills its worker when alone
is given up, as ``died(part, reason)``.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any, Protocol, TypeVar

from harness.errors import HarnessError

EXECUTORS = ("serial", "process", "dask")
DIED = "worker died: the worker process ended while running this run"

T = TypeVar("T")
R = TypeVar("R")
Split = Callable[[Any], list[Any]]


def _whole(item: T) -> list[T]:
    return [item]


class Executor(Protocol):
    workers: int

    def results(
        self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R], split: Split = _whole
    ) -> Iterator[R]: ...


class Serial:
    """Computes each item in this process (for debugging and for tiny sweeps)."""

    workers = 1

    def results(
        self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R], split: Split = _whole
    ) -> Iterator[R]:
        for item in items:
            yield work(item)


def _worker_init() -> None:
    # Ctrl-C is the coordinator's to handle: workers ignore it and are shut down by it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _process_pool(workers: int) -> ProcessPoolExecutor:
    context = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init)


class ProcessPool:
    """A pool of spawned processes, ``4 x workers`` items in flight. A process that dies breaks the whole
    pool: every item in flight with it runs again alone in a pool of one, and the pool is rebuilt."""

    def __init__(self, workers: int):
        self.workers = workers

    def results(
        self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R], split: Split = _whole
    ) -> Iterator[R]:
        pending = deque(items)
        pool = _process_pool(self.workers)
        in_flight: dict[Future, T] = {}
        try:
            while pending or in_flight:
                while pending and len(in_flight) < 4 * self.workers:
                    item = pending.popleft()
                    in_flight[pool.submit(work, item)] = item
                done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                broken = []
                for future in done:
                    item = in_flight.pop(future)
                    try:
                        yield future.result()
                    except BrokenProcessPool:
                        broken.append(item)
                if broken:
                    pool.shutdown(wait=False, cancel_futures=True)
                    broken += list(in_flight.values())
                    in_flight.clear()
                    for part in (p for item in broken for p in split(item)):
                        yield self._alone(work, part, died)
                    pool = _process_pool(self.workers)
        finally:
            pool.shutdown(wait=False, cancel_futures=True)

    @staticmethod
    def _alone(work: Callable[[T], R], item: T, died: Callable[[T, str], R]) -> R:
        with _process_pool(1) as solo:
            try:
                return solo.submit(work, item).result()
            except BrokenProcessPool:
                return died(item, DIED)


def _batch(work: Callable[[T], R], items: Sequence[T]) -> list[R]:
    return [work(item) for item in items]


class NoWorkers(HarnessError):
    """The cluster has had no worker for longer than the stated wait."""


class DaskCluster:
    """Items go to the cluster in small batches (a batch of a few runs keeps the scheduler's per-task cost
    small beside the runs); results are fetched as each batch finishes, so none waits in a worker's memory.

    Any batch that cannot be fetched (its worker died, or died holding its result) is given up by the
    scheduler at once (``allowed-failures = 0``), and its items are computed again one at a time, alone
    in the cluster, once everything else is done: a death then is that item's own.

    No wait is unbounded: every wait returns each ``TICK`` seconds to check the cluster. Lost workers of a
    local cluster (``cluster``) are replaced; a cluster with no worker for ``worker_wait`` seconds fails
    the items it could not place (``died`` with the reason) and raises ``NoWorkers``.
    """

    MAX_BATCH = 8
    TICK = 2.0
    FETCH_TIMEOUT = 5.0  # a finished result that cannot be had within this is taken for lost

    def __init__(self, client: Any, workers: int, cluster: Any = None, worker_wait: float = 300.0):
        self.client = client
        self.workers = workers
        self.cluster = cluster
        self.worker_wait = worker_wait
        self._no_worker_since: float | None = None

    def results(
        self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R], split: Split = _whole
    ) -> Iterator[R]:
        items = list(items)
        size = max(1, min(self.MAX_BATCH, len(items) // (4 * self.workers)))
        pending = deque(items[i : i + size] for i in range(0, len(items), size))
        suspects: deque[T] = deque()
        in_flight: dict[Any, list[T]] = {}
        try:
            while pending or in_flight:
                while pending and len(in_flight) < 4 * self.workers:
                    batch = pending.popleft()
                    in_flight[self.client.submit(_batch, work, batch, pure=False)] = batch
                for future in self._wait(list(in_flight)):
                    batch = in_flight.pop(future)
                    rows = self._fetch(future)
                    if rows is None:
                        suspects += [part for item in batch for part in split(item)]
                    else:
                        yield from rows
            while suspects:
                future = self.client.submit(work, suspects[0], pure=False)
                in_flight[future] = []  # its item stays first among the suspects until it is fetched
                self._wait([future])
                del in_flight[future]
                row = self._fetch(future)
                item = suspects.popleft()
                yield died(item, DIED) if row is None else row
        except NoWorkers as exc:
            for batch in [*in_flight.values(), *pending, suspects]:
                for item in batch:
                    yield died(item, f"not computed: {exc}")
            raise
        finally:
            self.client.cancel(list(in_flight))

    def _wait(self, futures: list[Any]) -> list[Any]:
        """The futures of ``futures`` that are done (at least one), checking the cluster every tick."""
        from distributed import wait as dask_wait

        while True:
            try:
                done = dask_wait(futures, timeout=self.TICK, return_when="FIRST_COMPLETED").done
                # A result lost with its worker sends its future back to pending: the scheduler computes it
                # again, so it is waited for again, not fetched.
                done = [f for f in done if f.status != "pending"]
                if done:
                    return done
            except TimeoutError:
                self._check_scheduler()
                self._check_workers()
            except Exception:
                self._check_scheduler()
                raise

    def _check_workers(self) -> None:
        alive = len(self.client.nthreads())
        if self.cluster is not None and alive < self.workers:
            self._replace_lost()
        if alive:
            self._no_worker_since = None
            return
        now = time.monotonic()
        if self._no_worker_since is None:
            self._no_worker_since = now
        elif now - self._no_worker_since > self.worker_wait:
            where = "the local cluster" if self.cluster is not None else "the Dask scheduler"
            raise NoWorkers(f"{where} has had no worker for {self.worker_wait:g} s")

    def _replace_lost(self) -> None:
        """Start again the workers of the local cluster whose nanny has given up (``scale`` opens a
        worker for every name of the cluster's spec that has none)."""
        from distributed.core import Status

        gone = [
            name for name, w in self.cluster.workers.items() if w.status in (Status.closed, Status.failed)
        ]
        for name in gone:
            del self.cluster.workers[name]
        if gone or len(self.cluster.workers) < self.workers:
            self.cluster.scale(self.workers)

    def _fetch(self, future: Any) -> Any:
        """The future's result, or None when it cannot be had (its worker died, or died holding it)."""
        try:
            return future.result(timeout=self.FETCH_TIMEOUT)
        except Exception:  # KilledWorker, a lost result, a future cancelled with the scheduler, a timeout
            self._check_scheduler()
            return None
        finally:
            future.release()

    def _check_scheduler(self) -> None:
        if self.client.status != "running":
            raise HarnessError(
                f"lost the Dask scheduler (client {self.client.status}); the runs finished so far are "
                "stored: run the same command again to resume"
            )


def _unawaited_all_exit(record: logging.LogRecord) -> bool:
    """False for asyncio's report of a task that ended in Dask's ``AllExit`` with nothing awaiting it. A
    fetch that times out (``DaskCluster._fetch``: a finished result lost with its worker) cancels Dask's
    gather and leaves its waiting task behind; once the client closes, that task ends in ``AllExit``, and
    the report would come whenever the garbage collector finds it, at times after the harness's own error."""
    from distributed.client import AllExit

    return not (record.exc_info and isinstance(record.exc_info[1], AllExit))


@contextmanager
def executor(
    kind: str, workers: int | None = None, scheduler: str | None = None, worker_wait: float = 300.0
) -> Iterator[Executor]:
    """An executor of ``kind``; whatever it starts stops on exit.

    ``dask`` starts a local cluster of worker processes with one thread each on loopback, or connects to
    the running scheduler at ``scheduler``.
    """
    if kind not in EXECUTORS:
        raise HarnessError(f"unknown executor {kind!r} (valid: {', '.join(EXECUTORS)})")
    if kind == "serial":
        yield Serial()
        return
    n = workers or os.cpu_count() or 1
    if kind == "process":
        yield ProcessPool(n)
        return
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise HarnessError(
            "the dask executor needs the 'dask' extra: pip install 'metaheuristic-harness[dask]'"
        ) from None
    settings = {
        # A worker's death fails what it held at once; DaskCluster decides what to run again.
        "distributed.scheduler.allowed-failures": 0,
        # One task per single-threaded worker, the rest queued at the scheduler: a worker that dies
        # then holds only the batch it was computing.
        "distributed.scheduler.worker-saturation": 1.0,
        # A local cluster closes for good the nanny of a worker that is not back within this time, which a
        # worker that is killed again and again misses, restarting under load (the sweep then waited for
        # workers that would never come). The nanny restarts its worker; DaskCluster replaces the rest.
        "distributed.deploy.lost-worker-timeout": 10**7,
        # The statistical profiler samples the computing thread every 10 ms, slowing CPU-bound runs;
        # the monitors below poll far more often than a sweep needs (idle: 8.5% of a core -> 1.4%).
        "distributed.worker.profile.enabled": False,
        "distributed.admin.system-monitor.interval": "5s",
        "distributed.worker.memory.monitor-interval": "1s",
        "distributed.admin.tick.interval": "200ms",
    }
    logging.getLogger("asyncio").addFilter(_unawaited_all_exit)
    with dask.config.set(settings):
        cluster = None
        try:
            if scheduler:
                client = Client(scheduler, timeout=15)
                n = max(1, sum(client.nthreads().values()))
            else:
                cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                )
                client = Client(cluster)
        except OSError as exc:
            raise HarnessError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
        try:
            yield DaskCluster(client, n, cluster, worker_wait)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
