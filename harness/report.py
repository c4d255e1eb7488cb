"""A report from a results store: every table, figure and the index, and the per-run values beside them.

Everything is computed from the store's rows, so a report can be made from results produced anywhere.
Which problems share a table comes from their registry entries (``harness.layout``); the tables are built
by ``harness.stats_tables``, drawn by ``harness.figures`` and listed by ``harness.index``. A study names and
captions its tables in a layout file (``--layout``); without one they get names from their suites.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd

from harness import figures as fig
from harness import layout as lay
from harness import published, registry, stats
from harness.errors import HarnessError
from harness.index import Contents, write_index
from harness.stats_tables import floor_note, friedman_table, pairwise_table, score_tables, summary_table
from harness.store import Store

PER_RUN = "final-values.csv"


def spec_control(store: Store) -> str | None:
    """The control named by the newest sweep's spec, if any."""
    sweeps = store.sweeps()
    for text in reversed(sweeps["spec"].tolist()):
        try:
            control = tomllib.loads(text or "").get("control")
        except tomllib.TOMLDecodeError:
            continue
        if control:
            return control
    return None


def reconstructed_labels(runs: pd.DataFrame) -> list[str]:
    """Labels whose optimizer is marked as reconstructed in the registry."""
    found = []
    for label, opt in sorted(set(zip(runs["label"], runs["optimizer"], strict=True))):
        try:
            if registry.get_optimizer(opt).reconstructed:
                found.append(label)
        except HarnessError:
            pass
    return found


def scored_suites(problems: list[str]) -> list[str]:
    entries = [lay.entry(p) for p in problems]
    return sorted({e.suite for e in entries if e is not None and e.protocol and e.protocol.score_weights})


def per_run_values(runs: pd.DataFrame, values: pd.DataFrame, successes: pd.DataFrame) -> pd.DataFrame:
    """One row per run: its key fields, status and final value (and its success, where reported)."""
    out = values.assign(optimizer=runs["optimizer"], budget=runs["budget"])
    out = out[["label", "optimizer", "problem", "dim", "budget", "run", "status", "value"]]
    if len(successes):
        flags = runs["metrics"].map(lambda m: (m or {}).get("success"))
        out = out.assign(success=flags.where(runs["status"] == "ok"))
    return out.sort_values(["label", "problem", "dim", "run"], kind="stable")


def render(
    store_path: str | Path,
    out: str | Path,
    control: str | None = None,
    figures: bool = True,
    layout: str | Path | lay.Layout | None = None,
) -> Path:
    """Write every table and figure for the runs in ``store_path`` into ``out``; returns its README."""
    store_path, out = Path(store_path), Path(out)
    layout = layout if isinstance(layout, lay.Layout) else lay.load(layout)
    if not store_path.exists():
        raise HarnessError(f"no results store at {str(store_path)!r}")
    with Store(store_path) as store:
        runs = store.runs()
        control = control or spec_control(store)
        sweeps = store.sweeps()
    if runs.empty:
        raise HarnessError(f"{store_path} holds no runs")
    labels = list(dict.fromkeys(runs.sort_values("label", kind="stable")["label"]))
    if control is None:
        control = labels[0]
    if control not in labels:
        raise HarnessError(f"control {control!r} has no runs in {store_path} (labels: {', '.join(labels)})")
    labels = [lab for lab in labels if lab != control] + [control]
    values = stats.final_values(runs)
    successes = stats.success_counts(runs)
    problems = sorted(values["problem"].unique())
    found = lay.collections(problems, layout)
    lay.check(layout, found, scored_suites(problems))
    tables_dir, fig_dir = out / "tables", out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    contents = Contents(collections=found)
    drawn: list[tuple[lay.Collection, int, stats.Friedman | None]] = []
    for collection in found:
        for dim in sorted(values.loc[values["problem"].isin(collection.problems), "dim"].unique()):
            fr = add_collection(contents, collection, dim, values, successes, labels, control, layout)
            drawn.append((collection, dim, fr))
    for t in score_tables(values, published.unscored(runs)):
        t.name, t.caption = layout.name(t.name, t.caption)
        contents.tables.append(t)
        contents.kinds.add("score")
    names = [t.name for t in contents.tables]
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise HarnessError(f"{layout.source}: two tables are named {clash[0]!r} (a name needs {{dim}}?)")
    jobs: list[fig.Job] = []
    for collection, dim, fr in drawn if figures else ():
        if fr is not None:
            jobs.append((fig.plot_cd, (fr, fig_dir, f"cd-{collection.key}-D{dim}")))
        at_dim = runs[runs["dim"] == dim]
        present = [p for p in collection.problems if (at_dim["problem"] == p).any()]
        # each job gets only its problem's runs: they are copied to the process that draws it
        jobs += [
            (fig.plot_problem, (at_dim[at_dim["problem"] == p], p, dim, labels, fig_dir)) for p in present
        ]
        jobs += fig.best_solution_jobs(runs, present, dim, labels, fig_dir)
    contents.figures += fig.draw(jobs)
    reconstructed = reconstructed_labels(runs)
    names = [t.name for t in contents.tables]
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise HarnessError(f"{layout.source}: two tables are named {clash[0]!r} (a name needs {{dim}}?)")
    for t in contents.tables:
        if reconstructed:
            t.notes.append(
                f"{', '.join(reconstructed)}: update rules reconstructed from the papers' summaries; "
                "provisional."
            )
        t.write(tables_dir)
    per_run = out / PER_RUN
    per_run_values(runs, values, successes).to_csv(per_run, index=False)
    return write_index(out, contents, runs, sweeps, control, labels, reconstructed, layout, per_run)


def add_collection(
    contents: Contents,
    collection: lay.Collection,
    dim: int,
    values: pd.DataFrame,
    successes: pd.DataFrame,
    labels: list[str],
    control: str,
    layout: lay.Layout,
) -> stats.Friedman | None:
    """The summary tables of one collection at one dimension and, where they can be computed, its
    Friedman and pairwise tables (returning the Friedman test, for the CD diagram)."""
    v = values[values["problem"].isin(collection.problems) & (values["dim"] == dim)]
    verdicts = stats.rank_sum_verdicts(v, control)
    have = set(v["problem"])
    for group in collection.groups:
        present = [p for p in group.problems if p in have]
        if not present:
            continue
        name, caption = layout.name(group.key, group.title, dim)
        t = summary_table(name, caption, v, verdicts, labels, control, present, dim, successes)
        contents.tables.append(t)
        contents.kinds.add("summary")
        if any(row[1] == "Success" for row in t.rows):
            contents.kinds.add("success")
    where = f"{collection.title}, D = {dim}"
    na = int((verdicts["verdict"] == stats.NA).sum())
    if na:
        contents.notes.append(
            f"{where}: {na} comparison(s) n/a (a cell with fewer than {stats.MIN_RUNS} finished runs), named "
            "in the tables' notes and left out of every count and cross-problem test."
        )
    note = floor_note(verdicts)
    if note:
        contents.notes.append(f"{where}: {note}")
    means = stats.cell_matrix(v)
    means = means[[lab for lab in labels if lab in means.columns]]
    complete = stats.complete_rows(means)[0]
    if control not in means.columns or means.shape[1] < 3 or len(complete) < 2:
        return None
    medians = stats.cell_matrix(v, "median")[means.columns]
    name, caption = layout.name(
        f"friedman-{collection.key}", f"Friedman ranks over {len(complete)} {collection.title} problems", dim
    )
    t, fr = friedman_table(name, caption, means, control)
    contents.tables.append(t)
    name, caption = layout.name(
        f"pairwise-{collection.key}", f"{control} against each competitor, {collection.title}", dim
    )
    contents.tables.append(pairwise_table(name, caption, means, medians, verdicts, control))
    contents.kinds |= {"friedman", "pairwise"}
    return fr
