"""The ``harness`` command line: list, run, export."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from harness import registry, spec
from harness.errors import HarnessError
from harness.runner import EXECUTORS, sweep
from harness.store import Store, export


def _list(what: str) -> None:
    if what in ("all", "optimizers"):
        print("optimizers:")
        for name in registry.available_optimizers():
            try:
                info = registry.get_optimizer(name)
            except HarnessError as exc:
                print(f"  {name:<22} BROKEN: {exc}")
                continue
            choices = info.choices
            params = (
                ", ".join(
                    f"{k}={v!r}" + (f" {{{'|'.join(map(str, choices[k]))}}}" if k in choices else "")
                    for k, v in info.params.items()
                )
                or "no parameters"
            )
            flag = (" [reconstructed]" if info.reconstructed else "") + (
                " [lockstep]" if info.lockstep else ""
            )
            print(f"  {name:<22} {info.description}{flag}\n  {'':<22} {params}")
    if what in ("all", "problems"):
        print("problems:")
        for name in registry.available_problems():
            try:
                entry = registry.problem_entry(name)
            except HarnessError as exc:
                print(f"  {name:<26} BROKEN: {exc}")
                continue
            dims = "any" if entry.dims is None else ", ".join(map(str, entry.dims))
            default = "" if entry.default_dim is None else f" (default {entry.default_dim})"
            print(f"  {name:<26} dims {dims}{default}  {entry.description}")


def _run(args: argparse.Namespace) -> int:
    experiment = spec.load(args.spec)
    for flag in ("runs", "budget"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            raise HarnessError(f"--{flag} must be at least 1, got {value}")
    experiment = experiment.overridden(runs=args.runs, budget=args.budget)
    store = args.store or Path("results") / f"{experiment.name}.db"
    summary = sweep(
        experiment,
        store,
        executor_kind=args.executor,
        scheduler=args.scheduler,
        workers=args.workers,
        retry_failed=args.retry_failed,
        progress=not args.quiet,
        worker_wait=args.worker_wait,
        rerun=tuple(args.rerun or ()),
        keep_stale=args.keep_stale,
        group=args.group,
    )
    print(
        f"{experiment.name}: {summary.planned} planned, {summary.skipped} already stored, "
        f"{summary.completed} computed ({summary.failed} failed) -> {store}"
    )
    if summary.interrupted:
        print(
            "interrupted: every finished run is stored; run the same command again to resume", file=sys.stderr
        )
        return 130
    return 0


def _export(args: argparse.Namespace) -> int:
    if not Path(args.store).exists():
        raise HarnessError(f"no results store at {args.store!r}")
    out = args.out or Path(args.store).with_suffix(f".{args.format}")
    with Store(args.store) as store:
        n = store.count()
        export(store, out, args.format)
    print(f"{n} runs -> {out}")
    return 0


def _tables(args: argparse.Namespace) -> int:
    from harness.report import render  # matplotlib only when reporting

    out = args.out or Path("reports") / Path(args.store).stem
    index = render(args.store, out, control=args.control, figures=not args.no_figures, layout=args.layout)
    print(f"report -> {index}")
    return 0


def _repro(args: argparse.Namespace) -> int:
    from harness import repro

    cmp = repro.run(args.spec, args.expected, args.out, update=args.update)
    if cmp is None:
        print(f"expected results written to {args.expected}")
        return 0
    print(
        f"{len(cmp.exact)} runs identical, {len(cmp.close)} within 1e-9 relative, "
        f"{len(cmp.differ)} different "
        f"-> {Path(args.out) / 'REPORT.md'}"
    )
    for name, what in cmp.differ:
        print(f"  changed: {name}: {what}", file=sys.stderr)
    return 0 if cmp.ok else 1


def _plot(args: argparse.Namespace) -> int:
    if not Path(args.store).exists():
        raise HarnessError(f"no results store at {args.store!r}")
    with Store(args.store) as store:
        runs = store.runs("problem = ? AND label = ? AND status = 'ok'", (args.problem, args.optimizer))
    if runs.empty:
        raise HarnessError(f"no finished runs of {args.optimizer!r} on {args.problem!r} in {args.store}")
    runs = runs.sort_values(["best_value", "run"], kind="stable").reset_index(drop=True)
    if args.run == "best":
        row = runs.iloc[0]
    elif args.run == "median":
        row = runs.iloc[(len(runs) - 1) // 2]
    elif args.run.isdigit() and int(args.run) in set(runs["run"]):
        row = runs[runs["run"] == int(args.run)].iloc[0]
    else:
        raise HarnessError(f"--run must be best, median or a stored run index, got {args.run!r}")
    problem = registry.get_problem(args.problem, int(row["dim"]))
    if not hasattr(problem, "plot"):
        raise HarnessError(f"problem {args.problem!r} has no trajectory plots")
    for path in problem.plot(row["best_x"], Path(args.out), f"{args.optimizer} run {row['run']}"):
        print(path)
    return 0


def _import_published(args: argparse.Namespace) -> int:
    from harness.published import import_published

    n = import_published(args.name, args.store, args.entries)
    print(f"{n} published runs of {args.name} -> {args.store}")
    return 0


def _import(args: argparse.Namespace) -> int:
    from harness.published import import_file

    n = import_file(args.file, args.store)
    print(f"{n} imported runs of {args.file} -> {args.store}")
    return 0


def _score(args: argparse.Namespace) -> int:
    from harness import stats
    from harness.published import unscored
    from harness.stats_tables import score_tables

    if not Path(args.store).exists():
        raise HarnessError(f"no results store at {args.store!r}")
    with Store(args.store) as store:
        runs = store.runs()
    tables = score_tables(stats.final_values(runs), unscored(runs))
    if not tables:
        raise HarnessError(
            f"{args.store}: no suite with an official score has two or more labels with runs on all of its "
            "standard problems at every scored dimension"
        )
    for t in tables:
        print(t.markdown())
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="harness", description="Benchmark metaheuristic optimizers.")
    sub = p.add_subparsers(dest="command", required=True)
    ls = sub.add_parser("list", help="list registered optimizers and problems")
    ls.add_argument("what", nargs="?", default="all", choices=["all", "optimizers", "problems"])
    run = sub.add_parser("run", help="run (or resume) the sweep an experiment spec describes")
    run.add_argument("spec", help="experiment spec (TOML)")
    run.add_argument("--store", help="results database (default results/<name>.db)")
    run.add_argument("--executor", default="process", choices=EXECUTORS)
    run.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    run.add_argument("--scheduler", help="address of a running Dask scheduler (with --executor dask)")
    run.add_argument(
        "--worker-wait",
        type=float,
        default=300.0,
        metavar="SECONDS",
        help="with Dask: how long the sweep waits while the cluster has no worker before it fails the runs "
        "it could not place and stops (default 300)",
    )
    run.add_argument("--retry-failed", action="store_true", help="run again the runs stored as failed")
    run.add_argument(
        "--rerun", nargs="+", metavar="LABEL", help="recompute the stored runs of LABEL made by other code"
    )
    run.add_argument(
        "--keep-stale",
        action="store_true",
        help="use stored runs made by other code as they are (recorded in the sweep manifest)",
    )
    run.add_argument(
        "--group", type=int, help="runs of a cell computed together (default: the spec's, 16); same results"
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--runs", type=int, help="override the spec's runs (a quick look)")
    run.add_argument("--budget", type=int, help="override the spec's budget in evaluations (a quick look)")
    tb = sub.add_parser("tables", help="render tables and figures from a results store")
    tb.add_argument("--store", required=True)
    tb.add_argument("--control", help="the label to compare against (default: the spec's control)")
    tb.add_argument("--out", help="output folder (default reports/<store name>)")
    tb.add_argument("--no-figures", action="store_true", help="tables only")
    tb.add_argument("--layout", help="a study's table names and captions (TOML with a [report] table)")
    rp = sub.add_parser(
        "repro", help="run the reproducibility spec afresh and compare it with the expected file"
    )
    rp.add_argument("--spec", default="experiments/repro.toml")
    rp.add_argument("--expected", default="experiments/repro-expected.json")
    rp.add_argument("--out", default="reports/repro")
    rp.add_argument(
        "--update", action="store_true", help="rewrite the expected file from this run (explicit)"
    )
    pu = sub.add_parser("plot-uav", help="draw a stored multi-drone solution (2D map, 3D view, safety)")
    pu.add_argument("--store", required=True)
    pu.add_argument("--problem", required=True, help="for example uav-1")
    pu.add_argument("--optimizer", required=True, help="the optimizer's label")
    pu.add_argument("--run", default="best", help="best, median or a run index")
    pu.add_argument(
        "--out", required=True, help="file stem: writes STEM-2d.png, STEM-3d.png, STEM-safety.png"
    )
    ip = sub.add_parser("import-published", help="write a published data set's runs into a store")
    ip.add_argument("name", help="the data set, e.g. cec2017-competition")
    ip.add_argument("--store", required=True)
    ip.add_argument("--entries", nargs="+", help="only these entries (default: all)")
    im = sub.add_parser(
        "import", help="write runs made elsewhere (CSV or Parquet, one row per run) into a store"
    )
    im.add_argument("file")
    im.add_argument("--store", required=True)
    sc = sub.add_parser("score", help="the official score of each suite that defines one")
    sc.add_argument("--store", required=True)
    ex = sub.add_parser("export", help="write every stored run as Parquet or CSV")
    ex.add_argument("--store", required=True)
    ex.add_argument("--format", default="parquet", choices=["parquet", "csv"])
    ex.add_argument("--out", help="output file (default: the store's path with the format's suffix)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        if args.command == "list":
            _list(args.what)
            return 0
        commands = {
            "run": _run,
            "export": _export,
            "tables": _tables,
            "repro": _repro,
            "plot-uav": _plot,
            "import-published": _import_published,
            "import": _import,
            "score": _score,
        }
        return commands[args.command](args)
    except HarnessError as exc:
        print(f"harness: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("harness: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keep Python's exit-time flush quiet
        return 0


if __name__ == "__main__":
    sys.exit(main())
