"""The report's figures (PNG): convergence and final values per problem, each optimizer's best solution
for problems that draw their solutions, and the critical-difference diagram."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from harness import registry, stats  # noqa: E402
from harness.errors import HarnessError  # noqa: E402
from harness.evaluator import CEC_FRACTIONS, ZERO_ERROR, curve_marks, marks  # noqa: E402

FLOOR = ZERO_ERROR  # errors of 0 are drawn at the zero threshold on log axes

# A figure to draw: a function and its arguments; the function returns the path it wrote, or a list of them.
Job = tuple[Callable[..., Path | list[Path]], tuple[Any, ...]]


def draw(jobs: Sequence[Job]) -> list[Path]:
    """Run figure jobs, which share nothing, and return the paths they wrote in job order. With several
    cores they run in worker processes forked from this one, which have matplotlib loaded already (a
    worker started afresh would spend seconds importing it again)."""
    workers = min(len(jobs), os.cpu_count() or 1)
    if workers < 2 or "fork" not in multiprocessing.get_all_start_methods():
        results = [f(*args) for f, args in jobs]
    else:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            results = [r.result() for r in [pool.submit(f, *args) for f, args in jobs]]
    return [p for r in results for p in (r if isinstance(r, list) else [r])]


def plot_problem(runs: pd.DataFrame, problem: str, dim: int, labels: list[str], out: Path) -> Path:
    """Convergence (median and interquartile band over runs, log scale) and a box plot of final values."""
    sub = runs[(runs["problem"] == problem) & (runs["dim"] == dim) & (runs["status"] == "ok")]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    finals = []
    for i, lab in enumerate(labels):
        g = sub[sub["label"] == lab]
        if g.empty:
            finals.append([])
            continue
        budget = int(g["budget"].iloc[0])
        if g["curve"].isna().any():  # runs made elsewhere: only their checkpoints
            curves = np.maximum(np.array(g["checkpoints"].tolist(), float), FLOOR)
            x = marks(budget, CEC_FRACTIONS)
        else:
            curves = np.maximum(np.array(g["curve"].tolist(), float), FLOOR)
            x = curve_marks(budget, curves.shape[1])
        q1, med, q3 = np.percentile(curves, [25, 50, 75], axis=0)
        # ten colours, then the same ten dashed, and so on: no two labels drawn alike
        style = dict(color=f"C{i % 10}", ls=("-", "--", "-.", ":")[i // 10 % 4])
        line = ax.plot(x, med, label=lab, lw=1.4, **style)[0]
        ax.fill_between(x, q1, q3, color=line.get_color(), alpha=0.15, lw=0)
        finals.append(np.maximum(curves[:, -1], FLOOR))
    what = "error" if sub["f_opt"].notna().any() else "best value"
    ax.set(
        yscale="log",
        xlabel="function evaluations",
        ylabel=f"{what} (median, IQR)",
        title=f"{problem}, D = {dim}",
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    bx.boxplot([f if len(f) else [np.nan] for f in finals], showfliers=True)
    bx.set_xticks(range(1, len(labels) + 1), labels, rotation=45, ha="right", fontsize=8)
    bx.set(yscale="log", ylabel=f"final {what}", title="final values over runs")
    bx.grid(alpha=0.3)
    fig.tight_layout()
    path = out / f"{problem}-D{dim}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def best_solution_jobs(
    runs: pd.DataFrame, problems: list[str], dim: int, labels: list[str], out: Path
) -> list[Job]:
    """For problems that draw their solutions (a ``plot`` method): each optimizer's best run."""
    jobs: list[Job] = []
    for problem in problems:
        sub = runs[(runs["problem"] == problem) & (runs["dim"] == dim) & (runs["status"] == "ok")]
        try:
            p = registry.get_problem(problem, int(dim))
        except HarnessError:
            continue
        if not hasattr(p, "plot"):
            continue
        for lab in labels:
            g = sub[sub["label"] == lab].sort_values(["best_value", "run"], kind="stable")
            if len(g):
                best = g.iloc[0]
                title = f"{lab} best run {best['run']}"
                jobs.append((plot_best_solution, (p, best["best_x"], out / f"{problem}-{lab}-best", title)))
    return jobs


def plot_best_solution(problem: Any, x: list[float], path: Path, title: str) -> list[Path]:
    """The problem's own figures of one solution, less its safety profile (written, but not listed)."""
    return [q for q in problem.plot(x, path, title) if not q.name.endswith("-safety.png")]


def plot_cd(fr: stats.Friedman, out: Path, name: str) -> Path:
    """Critical-difference diagram (Nemenyi): mean ranks on an axis, cliques closer than CD joined."""
    cd = stats.nemenyi_cd(fr.k, fr.n_problems)
    r = fr.mean_ranks.sort_values()
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.28 * fr.k))
    lo, hi = 1, fr.k
    ax.hlines(0, lo, hi, color="k")
    for t in range(lo, hi + 1):
        ax.vlines(t, 0, 0.08, color="k")
        ax.text(t, 0.12, str(t), ha="center", fontsize=8)
    half = (len(r) + 1) // 2
    for i, (lab, rank) in enumerate(r.items()):
        left = i < half
        y = -0.25 - 0.22 * (i if left else len(r) - 1 - i)
        xt = lo - 0.3 if left else hi + 0.3
        ax.plot([rank, rank, xt], [0, y, y], color="k", lw=0.8)
        ax.text(xt, y, f"{lab} ({rank:.2f})", ha="right" if left else "left", va="center", fontsize=8)
    values, level = r.to_numpy(), 0
    for i in range(len(values)):
        j = np.searchsorted(values, values[i] + cd, side="right") - 1
        if j > i and (i == 0 or np.searchsorted(values, values[i - 1] + cd, side="right") - 1 < j):
            ax.hlines(-0.08 - 0.07 * level, values[i] - 0.03, values[j] + 0.03, color="tab:red", lw=2.5)
            level += 1
    ax.hlines(0.35, lo, lo + cd, color="tab:blue", lw=2)
    ax.text(lo + cd / 2, 0.42, f"CD = {cd:.2f}", ha="center", fontsize=8, color="tab:blue")
    ax.set_xlim(lo - 2.5, hi + 2.5)
    ax.set_ylim(-0.35 - 0.22 * half, 0.55)
    ax.axis("off")
    fig.tight_layout()
    path = out / f"{name}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
