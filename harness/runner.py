"""Running: one run from its key, and a resumable sweep of many runs over an executor.

Runs compute on an executor (``harness.executors``: serial, process pool, Dask). Workers only compute;
the coordinating process alone writes the store, one transaction per finished group of runs, so a sweep
killed at any moment loses at most the runs in flight, and running the same spec again fills only the gaps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits
from tqdm import tqdm

from harness import registry
from harness.environment import versions
from harness.errors import HarnessError
from harness.evaluator import Evaluator, Outcome
from harness.executors import EXECUTORS, executor
from harness.file_optimizers import check_importable
from harness.keys import RunKey
from harness.problem import Problem
from harness.restarts import restarting
from harness.spec import Experiment
from harness.store import Store, now, sweep_lock
from harness.streams import Streams, is_lockstep

__all__ = [
    "EXECUTORS",
    "RunResult",
    "groups",
    "run_group",
    "run_many",
    "run_once",
    "run_one",
    "run_row",
    "sweep",
]


@dataclass
class RunResult:
    """A finished run: its outcome, its status (``ok`` or ``failed``) and, for a failure, why."""

    outcome: Outcome
    status: str = "ok"
    message: str = ""
    metrics: dict[str, Any] | None = None

    @property
    def best_value(self) -> float:
        return self.outcome.best_value

    @property
    def error(self) -> float | None:
        return self.outcome.error

    @property
    def evaluations(self) -> int:
        return self.outcome.evaluations


def _drive(
    fn: Callable[..., Any],
    problem: Problem,
    budget: int,
    seeds: list[Any],
    params: dict[str, Any],
    target_stop: bool = False,
    restart: bool = True,
) -> list[RunResult]:
    """Run ``fn`` on ``problem`` once per seed: all at once for a lockstep optimizer, one by one for the
    others; with ``restart``, an optimizer that returns early is started again (``harness.restarts``). An
    exception in the optimizer fails the run and keeps what it computed; in a group, every run of the group
    is computed again alone, so that a run's result never depends on its group."""
    lockstep = is_lockstep(fn)
    again = (fn, problem, budget)
    if len(seeds) > 1 and not lockstep:
        return [r for seed in seeds for r in _drive(*again, [seed], params, target_stop, restart)]
    rngs = [np.random.default_rng(seed) for seed in seeds]
    evaluator = Evaluator(problem, budget, runs=len(rngs), lockstep=lockstep, target_stop=target_stop)
    try:
        with threadpool_limits(1):
            view, rng = evaluator.view, Streams(rngs) if lockstep else rngs[0]
            gen = restarting(fn, view, rng, params, evaluator) if restart else fn(view, rng, **params)
            evaluator.drive(gen)
            return [_result(problem, o) for o in evaluator.outcomes]
    except Exception as exc:
        if len(seeds) > 1:
            return [r for seed in seeds for r in _drive(*again, [seed], params, target_stop, restart)]
        reason = f"{type(exc).__name__}: {exc}".splitlines()[0]
        return [RunResult(o, "failed", reason) for o in evaluator.outcomes]


def _result(problem: Problem, o: Outcome) -> RunResult:
    metrics = problem.metrics(o.best_x) if o.best_x is not None else None
    if o.tracks_feasibility:
        metrics = {**(metrics or {}), "fe_first_feasible": o.first_feasible}
    return RunResult(o, metrics=metrics)


def run_once(
    optimizer: str | Callable[..., Any],
    problem: str | Problem,
    budget: int,
    seed: int | np.random.SeedSequence,
    *,
    target_stop: bool = False,
    restart: bool = True,
    **params: Any,
) -> RunResult:
    """One run of ``optimizer`` (a registered name or a generator function) on ``problem`` (a name at its
    default dimension, or a ``Problem``) with ``budget`` evaluations; ``params`` override the defaults."""
    return run_many(optimizer, problem, budget, [seed], target_stop=target_stop, restart=restart, **params)[0]


def run_many(
    optimizer: str | Callable[..., Any],
    problem: str | Problem,
    budget: int,
    seeds: list[int | np.random.SeedSequence],
    *,
    target_stop: bool = False,
    restart: bool = True,
    **params: Any,
) -> list[RunResult]:
    """One run per seed, as ``run_once`` computes each, computed together by a lockstep optimizer."""
    if isinstance(optimizer, str):
        info = registry.get_optimizer(optimizer)
        fn, params = info.function, info.resolve(params)
    else:
        fn = optimizer
    if isinstance(problem, str):
        problem = registry.get_problem(problem)
    Evaluator(problem, budget)  # a bad budget is the caller's mistake: raise it, do not record it
    return _drive(fn, problem, budget, list(seeds), params, target_stop, restart)


def run_group(keys: tuple[RunKey, ...]) -> list[dict[str, Any]]:
    """Compute the runs named by ``keys`` (runs of one cell) together and return their store rows (what
    every executor computes)."""
    key = keys[0]
    try:
        info = registry.get_optimizer(key.optimizer)
        problem = registry.get_problem(key.problem, key.dim)
        seeds = [k.seed_sequence() for k in keys]
        args = (info.function, problem, key.budget, seeds, dict(key.params), key.target_stop, key.restart)
        results = _drive(*args)
    except Exception as exc:  # e.g. a plugin that no longer loads in this worker
        results = [_failure(k, f"{type(exc).__name__}: {exc}") for k in keys]
    return [run_row(k, r) for k, r in zip(keys, results, strict=True)]


def run_one(key: RunKey) -> dict[str, Any]:
    """Compute the run named by ``key`` alone and return its store row."""
    return run_group((key,))[0]


def code_of(key: RunKey) -> dict[str, dict[str, str]] | None:
    """The identity of the code that computes the run of ``key``: its optimizer's and its problem family's
    distribution, version and source hash, and the hash of the harness modules every run passes through
    (None where the optimizer does not load)."""
    try:
        optimizer = registry.get_optimizer(key.optimizer).code
    except HarnessError:
        return None
    return {
        "optimizer": optimizer,
        "problem": registry.family_code(key.problem),
        "harness": registry.harness_code(),
    }


def _failure(key: RunKey, message: str) -> RunResult:
    return RunResult(Outcome(budget=key.budget), "failed", message.splitlines()[0])


def run_row(key: RunKey, result: RunResult) -> dict[str, Any]:
    """The store row of a finished (or failed) run."""
    seed = key.seed_sequence()
    o = result.outcome
    return {
        "digest": key.digest,
        **key.identity(),
        "iterations": key.iterations,
        "restart": key.restart,
        "seed": {"entropy": seed.entropy, "spawn_key": list(seed.spawn_key)},
        "status": result.status,
        "message": result.message,
        "evaluations": o.evaluations,
        "stopped": o.stopped,
        "best_value": o.best_value,
        "f_opt": o.f_opt,
        "error": o.error,
        "checkpoints": o.checkpoints,
        "curve": o.curve,
        "best_x": None if o.best_x is None else o.best_x.tolist(),
        "out_of_bounds": o.out_of_bounds,
        "nonfinite": o.nonfinite,
        "restarts": o.restarts,
        "metrics": result.metrics,
        "wall_time": o.wall_time,
        "versions": versions(),
        "finished_at": now(),
        "code": code_of(key),
    }


def probe(plan: list[RunKey]) -> None:
    """Start every optimizer configuration of ``plan`` once on each of its problems, up to its first batch,
    and evaluate nothing: a parameter the optimizer rejects (a bad value, a population too small) is a
    one-line error before any run, not a failure of every run."""
    seen = set()
    with threadpool_limits(1):  # one scan of the loaded libraries for every configuration
        for key in plan:
            config = (key.label, key.problem, key.dim, key.budget)
            if config in seen:
                continue
            seen.add(config)
            info = registry.get_optimizer(key.optimizer)
            lockstep = is_lockstep(info.function)
            evaluator = Evaluator(registry.get_problem(key.problem, key.dim), key.budget, lockstep=lockstep)
            settings = ", ".join(f"{k}={v!r}" for k, v in key.params if info.params.get(k) != v) or "defaults"
            where = f"optimizer {key.label!r} ({settings}) on {key.problem} D={key.dim}"
            try:
                rng = Streams([key.rng()]) if lockstep else key.rng()
                gen = info.function(evaluator.view, rng, **dict(key.params))
                first = next(gen)
                gen.close()
            except StopIteration:
                raise HarnessError(f"{where} yielded nothing") from None
            except Exception as exc:
                raise HarnessError(
                    f"{where} does not start: {type(exc).__name__}: {exc}".splitlines()[0]
                ) from None
            batch = first[0] if isinstance(first, tuple) else first
            if getattr(batch, "ndim", 0) >= 2 and batch.shape[-2] == 0:
                raise HarnessError(f"{where} yields an empty batch")


def _count_labels(keys: Any) -> dict[str, int]:
    counts: dict[str, int] = {}
    for k in keys:
        counts[k.label] = counts.get(k.label, 0) + 1
    return counts


def stale_runs(
    plan: list[RunKey], store: Store, rerun: tuple[str, ...], keep_stale: bool, where: str | Path
) -> set[str]:
    """Digests of the planned runs the store holds from other code than this (other distribution, version
    or source of the optimizer or the problem family, or none recorded). Unless each of their labels is to
    be rerun or ``keep_stale`` is set, that is a one-line error naming the labels."""
    labels = {k.label for k in plan}
    unknown = sorted(set(rerun) - labels)
    if unknown:
        raise HarnessError(
            f"--rerun: no label {unknown[0]!r} in this spec (labels: {', '.join(sorted(labels))})"
        )
    codes = store.codes()
    current: dict[tuple[str, str], Any] = {}
    stale = set()
    for k in plan:
        if k.digest in codes:
            ident = current.setdefault((k.optimizer, k.problem), code_of(k))
            if codes[k.digest][1] != ident:
                stale.add(k.digest)
    left = _count_labels(k for k in plan if k.digest in stale and k.label not in rerun)
    if left and not keep_stale:
        which = ", ".join(f"{label} ({n})" for label, n in sorted(left.items()))
        raise HarnessError(
            f"{where}: stored runs of {which} came from other code than this (optimizer or problem source, "
            f"version or distribution changed); --rerun {' '.join(sorted(left))} recomputes them, "
            "--keep-stale uses them as they are"
        )
    return stale


def groups(keys: list[RunKey], size: int) -> list[tuple[RunKey, ...]]:
    """The runs of ``keys`` in groups of at most ``size`` runs of one cell (the unit of work: a lockstep
    optimizer computes a group at once, the others run by run)."""
    cells: dict[tuple[Any, ...], list[RunKey]] = {}
    for k in keys:
        cells.setdefault(
            (k.label, k.optimizer, k.params, k.problem, k.dim, k.budget, k.target_stop), []
        ).append(k)
    return [tuple(runs[i : i + size]) for runs in cells.values() for i in range(0, len(runs), size)]


def _died(keys: tuple[RunKey, ...], reason: str) -> list[dict[str, Any]]:
    return [run_row(k, _failure(k, reason)) for k in keys]


def _alone(keys: tuple[RunKey, ...]) -> list[tuple[RunKey, ...]]:
    """A group whose worker died is computed again run by run: only a run that kills its worker alone is
    given up."""
    return [(k,) for k in keys]


@dataclass
class SweepSummary:
    planned: int
    skipped: int
    completed: int
    failed: int
    interrupted: bool = False


def sweep(
    experiment: Experiment,
    store_path: str | Path,
    *,
    executor_kind: str = "process",
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress: bool = True,
    worker_wait: float = 300.0,
    rerun: tuple[str, ...] = (),
    keep_stale: bool = False,
    group: int | None = None,
) -> SweepSummary:
    """Run every run of ``experiment`` that the store lacks; see the module docstring. Every check that can
    fail (parameters, the store's holder, protocols, stale runs) comes before any executor is started."""
    if workers is not None and workers < 1:
        raise HarnessError(f"--workers must be at least 1, got {workers}")
    if group is not None and group < 1:
        raise HarnessError(f"--group must be at least 1, got {group}")
    if scheduler and executor_kind != "dask":
        raise HarnessError("--scheduler goes with --executor dask")
    from harness.published import check_protocol  # here: workers import this module, and never need pandas

    plan = experiment.plan()
    if executor_kind == "dask":
        check_importable(plan)
    probe(plan)
    with sweep_lock(store_path), Store(store_path) as store:
        check_protocol([*store.cells(), *{("computed", k.label, k.problem, k.dim, k.budget) for k in plan}])
        stored = store.statuses()
        stale = stale_runs(plan, store, rerun, keep_stale, store_path)
        todo = [
            k
            for k in plan
            if k.digest not in stored
            or (retry_failed and stored[k.digest] == "failed")
            or (k.digest in stale and k.label in rerun)
        ]
        kept = _count_labels(k for k in plan if k.digest in stale and k.label not in rerun) or None
        summary = SweepSummary(len(plan), len(plan) - len(todo), 0, 0)
        with executor(executor_kind, workers, scheduler, worker_wait) as pool:
            sweep_id = store.start_sweep(
                name=experiment.name,
                spec_hash=experiment.spec_hash,
                spec=experiment.text,
                executor=executor_kind,
                workers=pool.workers,
                versions=versions(),
                planned=summary.planned,
                skipped=summary.skipped,
                stale_kept=kept,
            )
            bar = tqdm(
                total=len(plan),
                initial=summary.skipped,
                unit="run",
                desc=experiment.name,
                disable=not progress,
                dynamic_ncols=True,
            )
            batches = pool.results(run_group, groups(todo, group or experiment.group), _died, _alone)
            status = "aborted"  # unless the loop below ends or is interrupted
            try:
                for rows in batches:
                    store.put_many(rows)
                    summary.completed += len(rows)
                    summary.failed += sum(row["status"] == "failed" for row in rows)
                    bar.update(len(rows))
                    bar.set_postfix(failed=summary.failed, refresh=False)
                status = "finished"
            except KeyboardInterrupt:
                summary.interrupted, status = True, "interrupted"
            finally:
                batches.close()
                bar.close()
                store.finish_sweep(
                    sweep_id, completed=summary.completed, failed=summary.failed, status=status
                )
    return summary
