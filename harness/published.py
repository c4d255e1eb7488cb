"""Runs made elsewhere, into a store: a published data set, or a user's file of results.

A published data set registers under the entry-point group ``harness.published`` (a callable returning a
``PublishedRuns``); ``harness import-published NAME --store S`` writes its runs. ``harness import FILE``
takes a CSV or Parquet file with one row per run (``label``, ``problem``, ``dim``, ``run``, ``error`` or
``value``; optional ``checkpoints``, 14 values, ``budget``, and ``digits``, the significant digits the
values were printed with). Both are stored as ordinary runs marked in
the ``origin`` column (``published`` or ``imported``), with their checkpoints and no curve beyond them, so
tables, statistics and figures treat them as competitors.

Published runs compare only under their own protocol: a store that holds them takes no run on another
problem or dimension, or at another budget, and the published runs cover only the suite's standard set
(CEC 2017's F2, say, is left out), whichever side comes first.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness import registry
from harness.errors import HarnessError, unknown
from harness.evaluator import CEC_FRACTIONS, ZERO_ERROR
from harness.store import Store, now

GROUP = "harness.published"
Cell = tuple[str, str, str, int, int]  # origin, label, problem, dim, budget


@dataclass(frozen=True)
class PublishedRuns:
    """A published data set of runs: ``load(entries)`` returns one row per run with columns ``entry``,
    ``problem``, ``dim``, ``run``, ``checkpoints`` (the errors at the CEC checkpoints) and ``error`` (the
    final error); each entry is stored under the label ``f"{entry} {label_suffix}"``."""

    name: str
    description: str
    entries: tuple[str, ...]
    label_suffix: str
    load: Callable[[list[str] | None], pd.DataFrame]
    sha256: str
    digits: Mapping[str, int] = field(default_factory=dict)  # entry -> significant digits it printed
    summary_only: tuple[str, ...] = ()  # entries that published a summary only, never runs


def unscored(runs: pd.DataFrame) -> dict[str, str]:
    """Label -> why it is missing, for the entries of the published data sets in ``runs`` that published no
    runs: a score or ranking made here leaves them out, which a reader comparing it with the data set's own
    ranking needs to know."""
    names = {v.get("published") for v in runs.loc[runs["origin"] == "published", "versions"] if v}
    out = {}
    for name in sorted(n for n in names if n in datasets()):
        data = dataset(name)
        for entry in data.summary_only:
            out[f"{entry} {data.label_suffix}"] = f"{name} holds its summary only, not its runs"
    return out


@functools.cache
def datasets() -> dict[str, Any]:
    return {ep.name: ep for ep in entry_points(group=GROUP)}


def dataset(name: str) -> PublishedRuns:
    ep = datasets().get(name)
    if ep is None:
        raise unknown("published data set", name, datasets())
    return ep.load()()


def _digest(content: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()[:32]


def _row(origin: str, source: dict[str, str], label: str, problem: str, dim: int, run: int, budget: int,
         error: float, checkpoints: list[float] | None, digits: int | None) -> dict[str, Any]:  # fmt: skip
    f_opt = registry.problem_entry(problem).f_opt
    return {
        "digest": _digest(
            {
                "origin": origin,
                **source,
                "label": label,
                "problem": problem,
                "dim": dim,
                "run": run,
                "budget": budget,
            }
        ),  # fmt: skip
        "label": label,
        "optimizer": label,
        "params": {},
        "problem": problem,
        "dim": dim,
        "budget": budget,
        "run": run,
        "status": "ok",
        "message": "",
        "evaluations": budget,
        "stopped": "budget",
        "best_value": error + (f_opt or 0.0),
        "f_opt": f_opt,
        "error": (0.0 if error < ZERO_ERROR else error) if f_opt is not None else None,
        "checkpoints": checkpoints,
        "curve": None,
        "metrics": {} if digits is None else {"digits": digits},
        "versions": source,
        "finished_at": now(),
        "code": {origin: source},
        "origin": origin,
    }


def check_protocol(cells: Iterable[Cell]) -> None:
    """One line if published runs and others in ``cells`` do not share the published protocol."""
    cells = list(cells)
    published = {(p, d): b for o, _, p, d, b in cells if o == "published"}
    if not published:
        return
    for origin, label, problem, dim, budget in cells:
        if origin != "published" and published.get((problem, dim)) != budget:
            dims = ", ".join(map(str, sorted({d for _, d in published})))
            raise HarnessError(
                f"runs of {label} on {problem} D={dim} at budget {budget} do not mix with the published runs "
                f"in this store, which cover their suite's standard problems at D = {dims} at its official "
                "budget only"
            )


def _standard(problem: str) -> bool:
    return "suite" in registry.problem_entry(problem).tags


def import_published(name: str, store_path: str | Path, entries: list[str] | None = None) -> int:
    """Write the runs of published data set ``name`` (or of some of its entries) into the store."""
    data = dataset(name)
    runs = data.load(entries)
    runs = runs[[_standard(p) for p in runs["problem"]]]
    source = {"published": data.name, "sha256": data.sha256}
    rows = []
    for r in runs.itertuples(index=False):
        entry = registry.problem_entry(r.problem)
        budget = entry.protocol.budget(int(r.dim))
        rows.append(_row("published", source, f"{r.entry} {data.label_suffix}", r.problem, int(r.dim),
                         int(r.run), budget, float(r.error), [float(c) for c in r.checkpoints],
                         data.digits.get(r.entry)))  # fmt: skip
    return _write(store_path, rows)


def _write(store_path: str | Path, rows: list[dict[str, Any]]) -> int:
    """Store ``rows`` (all of one origin) in one transaction, after the label and protocol checks."""
    with Store(store_path) as store:
        cells = store.cells()
        incoming = {(r["origin"], r["label"], r["problem"], r["dim"], r["budget"]) for r in rows}
        origins = {c[0] for c in incoming}
        taken = sorted({c[1] for c in incoming} & {c[1] for c in cells if c[0] not in origins})
        if taken:
            raise HarnessError(
                f"label {taken[0]!r} already names other runs in {store_path}; use another label"
            )
        check_protocol([*cells, *incoming])
        store.put_many(rows)
    return len(rows)


REQUIRED = ("label", "problem", "dim", "run")


def _read_file(path: Path) -> pd.DataFrame:
    try:
        if path.suffix == ".parquet":
            return pd.read_parquet(path)
        if path.suffix == ".csv":
            return pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise HarnessError(f"cannot read {str(path)!r}: {exc}".splitlines()[0]) from None
    raise HarnessError(
        f"{str(path)!r}: import reads .csv or .parquet files, not {path.suffix or 'no suffix'!r}"
    )


def _checkpoints(where: str, value: Any) -> list[float] | None:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return None
    if isinstance(value, str):
        value = json.loads(value) if value.strip().startswith("[") else value.split()
    try:
        cps = [float(v) for v in value]
    except (TypeError, ValueError):
        raise HarnessError(
            f"{where}: checkpoints must be {len(CEC_FRACTIONS)} numbers, got {value!r}"
        ) from None
    if len(cps) != len(CEC_FRACTIONS) or not all(np.isfinite(cps)) or min(cps) < 0:
        raise HarnessError(
            f"{where}: checkpoints must be {len(CEC_FRACTIONS)} finite errors >= 0 (at "
            f"{', '.join(map(str, CEC_FRACTIONS))} of the budget), got {len(cps)} values"
        )
    return cps


def _digits(where: str, value: Any) -> int | None:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return None
    if isinstance(value, bool) or not float(value).is_integer() or not 1 <= value <= 17:
        raise HarnessError(f"{where}: 'digits' (significant digits printed) must be 1..17, got {value!r}")
    return int(value)


def import_file(path: str | Path, store_path: str | Path) -> int:
    """Validate a file of runs made elsewhere (one row per run) and write it into the store; every mistake
    is a one-line error naming the file, the row and the valid choices."""
    path = Path(path)
    df = _read_file(path)
    columns = "label, problem, dim, run, error or value; optional: checkpoints, budget, digits"
    for c in REQUIRED:
        if c not in df.columns:
            raise HarnessError(f"{path}: missing column {c!r} (columns: {columns})")
    if "error" not in df.columns and "value" not in df.columns:
        raise HarnessError(f"{path}: needs a column 'error' or 'value' (columns: {columns})")
    source = {"imported": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    rows, seen = [], set()
    for i, r in enumerate(df.to_dict("records"), start=2 if path.suffix == ".csv" else 1):
        where = f"{path} row {i}"
        label, problem = r["label"], r["problem"]
        if not isinstance(label, str) or not label:
            raise HarnessError(f"{where}: 'label' must be a non-empty text, got {label!r}")
        try:
            entry = registry.problem_entry(str(problem))
            dim = registry.check_dim(entry, int(r["dim"]) if float(r["dim"]).is_integer() else r["dim"])
        except (HarnessError, TypeError, ValueError) as exc:
            raise HarnessError(f"{where}: {exc}") from None
        run = r["run"]
        if isinstance(run, float) and run.is_integer():
            run = int(run)
        if isinstance(run, bool) or not isinstance(run, int | np.integer) or run < 0:
            raise HarnessError(f"{where}: 'run' must be an integer >= 0, got {run!r}")
        if (label, problem, dim, run) in seen:
            raise HarnessError(f"{where}: a second row for {label} on {problem} D={dim} run {run}")
        seen.add((label, problem, dim, run))
        error = r.get("error")
        if error is None or (isinstance(error, float) and np.isnan(error)):
            if entry.f_opt is None:
                raise HarnessError(f"{where}: {problem!r} has no known optimum: give 'value' and not 'error'")
            error = float(r.get("value", np.nan)) - entry.f_opt
        if not np.isfinite(error) or error < 0:
            raise HarnessError(f"{where}: the final error must be a finite number >= 0, got {error!r}")
        budget = r.get("budget")
        if budget is None or (isinstance(budget, float) and np.isnan(budget)):
            if entry.protocol is None:
                raise HarnessError(f"{where}: no 'budget' given, and {problem!r} has no official protocol")
            budget = entry.protocol.budget(dim)
        if float(budget) < 1 or not float(budget).is_integer():
            raise HarnessError(f"{where}: 'budget' must be a positive integer, got {budget!r}")
        cps, digits = _checkpoints(where, r.get("checkpoints")), _digits(where, r.get("digits"))
        rows.append(_row("imported", source, label, problem, dim, run, int(budget), float(error), cps,
                         digits))  # fmt: skip
    if not rows:
        raise HarnessError(f"{path}: no rows")
    return _write(store_path, rows)
