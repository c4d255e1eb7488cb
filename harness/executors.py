"""Executors: where runs compute. ``serial`` (this process), ``process`` (a pool of spawned worker
processes), ``dask`` (a local Dask cluster, or a running one at ``--scheduler``).

Each executor's ``results(work, items, died)`` computes ``work(item)`` for every item and yields the
results in completion order; the caller (the runner) is the only one that stores them. A worker that dies
is never fatal: every item that was in flight with it is computed again alone, so that only the item that
kills its worker when alone is given up, as ``died(item, reason)``.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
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


class Executor(Protocol):
    workers: int

    def results(
        self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R]
    ) -> Iterator[R]: ...


class Serial:
    """Computes each item in this process (for debugging and for tiny sweeps)."""

    workers = 1

    def results(self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R]) -> Iterator[R]:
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

    def results(self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R]) -> Iterator[R]:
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
                    for item in broken:
                        yield self._alone(work, item, died)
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


class DaskCluster:
    """Items go to the cluster in small batches (a batch of a few runs keeps the scheduler's per-task cost
    small beside the runs); results are fetched as each batch finishes, so none waits in a worker's memory.

    Any batch that cannot be fetched (its worker died, or died holding its result) is given up by the
    scheduler at once (``allowed-failures = 0``), and its items are computed again one at a time, alone
    in the cluster, once everything else is done: a death then is that item's own.
    """

    MAX_BATCH = 8

    def __init__(self, client: Any, workers: int):
        self.client = client
        self.workers = workers

    def results(self, work: Callable[[T], R], items: Iterable[T], died: Callable[[T, str], R]) -> Iterator[R]:
        from distributed import wait as dask_wait

        items = list(items)
        size = max(1, min(self.MAX_BATCH, len(items) // (4 * self.workers)))
        pending = deque(items[i : i + size] for i in range(0, len(items), size))
        suspects: list[T] = []
        in_flight: dict[Any, list[T]] = {}
        try:
            while pending or in_flight:
                while pending and len(in_flight) < 4 * self.workers:
                    batch = pending.popleft()
                    in_flight[self.client.submit(_batch, work, batch, pure=False)] = batch
                try:
                    done = dask_wait(list(in_flight), return_when="FIRST_COMPLETED").done
                except Exception:
                    self._check_scheduler()
                    raise
                for future in done:
                    batch = in_flight.pop(future)
                    rows = self._fetch(future)
                    if rows is None:
                        suspects += batch
                    else:
                        yield from rows
            for item in suspects:
                row = self._fetch(self.client.submit(work, item, pure=False))
                yield died(item, DIED) if row is None else row
        finally:
            self.client.cancel(list(in_flight))

    def _fetch(self, future: Any) -> Any:
        """The future's result, or None when it cannot be had (its worker died, or died holding it)."""
        try:
            return future.result()
        except Exception:  # KilledWorker, a lost result, a future cancelled with the scheduler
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


@contextmanager
def executor(kind: str, workers: int | None = None, scheduler: str | None = None) -> Iterator[Executor]:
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
        # The statistical profiler samples the computing thread every 10 ms, slowing CPU-bound runs;
        # the monitors below poll far more often than a sweep needs (idle: 8.5% of a core -> 1.4%).
        "distributed.worker.profile.enabled": False,
        "distributed.admin.system-monitor.interval": "5s",
        "distributed.worker.memory.monitor-interval": "1s",
        "distributed.admin.tick.interval": "200ms",
    }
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
            yield DaskCluster(client, n)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
