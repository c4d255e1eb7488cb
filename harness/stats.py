"""Statistics for comparing optimizers: pure functions over DataFrames (see shared/specs/statistics.md).

Run-level input is a DataFrame with one row per run and columns ``label``, ``problem``, ``dim``, ``run``,
``status`` and ``value`` (the final error, or the best cost where no optimum is known); ``final_values``
makes it from the store's rows. Failed runs are excluded and counted, never ranked.

A cell (label, problem, dim) with fewer than ``MIN_RUNS`` finished runs (all its runs failed, or a single
run) is "n/a": it has no rank-sum verdict and no effect size, it is counted apart from wins, ties and
losses, and ``cell_matrix`` leaves it empty, so the cross-problem tests (which take a problems x optimizers
matrix of means or medians) leave its problem out and name it. One rule, applied the same way everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd
from scipy import stats

ALPHA = 0.05
MIN_RUNS = 2  # finished runs a cell needs to be tested at all
NA = "n/a"


def final_values(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per run: the error where the optimum is known (CEC rule applied), else the best value; NaN
    for a failed run. ``digits``: the significant digits a run's value was published with (its metric
    ``digits``, set for runs imported from printed tables), NaN for a value at full precision."""
    value = runs["error"].where(runs["f_opt"].notna(), runs["best_value"]).astype(float)
    value = value.where(runs["status"] == "ok")
    digits = runs["metrics"].map(lambda m: (m or {}).get("digits")) if "metrics" in runs else None
    return pd.DataFrame(
        {
            "label": runs["label"],
            "problem": runs["problem"],
            "dim": runs["dim"],
            "run": runs["run"],
            "status": runs["status"],
            "value": value,
            "digits": np.nan if digits is None else digits.astype(float),
        }
    )


def to_digits(values: np.ndarray, digits: int) -> np.ndarray:
    """Values rounded to ``digits`` significant digits, as C's ``%.<digits>g`` prints them (exactly: by
    the same decimal conversion, so a value read back from such a print is unchanged)."""
    return np.array([float(f"{v:.{digits}g}") for v in values], dtype=float)


def at_common_precision(a: np.ndarray, b: np.ndarray, digits: float) -> tuple[np.ndarray, np.ndarray]:
    """Two samples at the precision of the coarser one (``digits``: NaN when both are full precision).

    A published table printed to 6 digits turns 100 + 4.5e-13 into 100; comparing full-precision runs
    with it unrounded would rank a plateau both reached as a difference."""
    if np.isnan(digits):
        return a, b
    return to_digits(a, int(digits)), to_digits(b, int(digits))


def success_counts(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (problem, dim, label) whose finished runs report a ``success`` metric (a problem's own verdict
    on its best solution): successes and finished runs."""
    ok = runs[runs["status"] == "ok"]
    flags = ok["metrics"].map(lambda m: (m or {}).get("success"))
    ok = ok.assign(success=flags)[flags.notna()]
    if ok.empty:
        return pd.DataFrame(columns=["problem", "dim", "label", "successes", "n"])
    g = ok.groupby(["problem", "dim", "label"], sort=False)["success"]
    out = pd.DataFrame({"successes": g.apply(lambda s: int(s.astype(bool).sum())), "n": g.size()})
    return out.reset_index().astype({"successes": int, "n": int})


def summary(values: pd.DataFrame) -> pd.DataFrame:
    """Avg, Best, Std (sample), Median, Worst, runs and failed per (label, problem, dim)."""
    g = values.groupby(["label", "problem", "dim"], sort=False)["value"]
    out = pd.DataFrame(
        {
            "Avg": g.mean(),
            "Best": g.min(),
            "Std": g.std(ddof=1),
            "Median": g.median(),
            "Worst": g.max(),
            "runs": g.count(),
            "failed": g.apply(lambda v: int(v.isna().sum())),
        }
    )
    return out.reset_index()


def rank_sum(control: np.ndarray, other: np.ndarray, alpha: float = ALPHA) -> tuple[float, str]:
    """Two-sided Wilcoxon rank-sum (Mann-Whitney U) of one competitor against the control on one problem.

    Returns (p, verdict): ``+`` the control is significantly better (smaller), ``-`` significantly worse,
    ``=`` no significant difference (identical samples, e.g. all zero, are ``=``), ``n/a`` when a side has
    fewer than ``MIN_RUNS`` finished runs (p = NaN): too few to test, which is not a tie.
    """
    control, other = control[~np.isnan(control)], other[~np.isnan(other)]
    if len(control) < MIN_RUNS or len(other) < MIN_RUNS:
        return float("nan"), NA
    if np.ptp(np.concatenate([control, other])) == 0:
        return 1.0, "="
    res = stats.mannwhitneyu(control, other, alternative="two-sided")
    if res.pvalue >= alpha:
        return float(res.pvalue), "="
    # U of the control below its mean means the control's values are the smaller ones
    return float(res.pvalue), "+" if res.statistic < len(control) * len(other) / 2 else "-"


def rank_sum_floor(n_control: int, n_other: int) -> float:
    """The smallest two-sided rank-sum p that samples of these sizes can give (completely separated
    samples, computed by the same ``mannwhitneyu`` call the verdicts use): when it is not below alpha,
    every verdict is ``=`` whatever the runs are."""
    if n_control < MIN_RUNS or n_other < MIN_RUNS:
        return float("nan")
    low, high = np.arange(n_control, dtype=float), np.arange(n_control, n_control + n_other, dtype=float)
    return float(stats.mannwhitneyu(low, high, alternative="two-sided").pvalue)


def a12(control: np.ndarray, other: np.ndarray) -> float:
    """Vargha-Delaney A12 of the control against a competitor: the probability that a run of the control
    ends below (better than) a run of the competitor, ties counted half. 0.5: no effect; 1: the control
    is always better; 0: always worse. NaN when a side has fewer than ``MIN_RUNS`` finished runs."""
    control, other = control[~np.isnan(control)], other[~np.isnan(other)]
    if len(control) < MIN_RUNS or len(other) < MIN_RUNS:
        return float("nan")
    c, o = control[:, None], other[None, :]
    return float(np.mean(c < o) + 0.5 * np.mean(c == o))


def rank_sum_verdicts(values: pd.DataFrame, control: str, alpha: float = ALPHA) -> pd.DataFrame:
    """Per (problem, dim, competitor): the rank-sum p and verdict against ``control``, A12 and the finished
    runs on each side; ``digits``: the significant digits both sides were compared at (the coarser side's
    published precision, ``at_common_precision``), NaN for full precision."""
    columns = ["problem", "dim", "label", "p", "verdict", "a12", "n_control", "n_other", "digits"]
    if "digits" not in values:
        values = values.assign(digits=np.nan)
    rows = []
    for (problem, dim), g in values.groupby(["problem", "dim"], sort=False):
        mine = g["label"] == control
        if not mine.any():
            continue
        ref = g.loc[mine, "value"].to_numpy(float)
        for label, h in g[~mine].groupby("label", sort=False):
            digits = np.fmin(g.loc[mine, "digits"].min(), h["digits"].min())
            a, b = at_common_precision(ref, h["value"].to_numpy(float), digits)
            p, verdict = rank_sum(a, b, alpha)
            n_control, n_other = int((~np.isnan(a)).sum()), int((~np.isnan(b)).sum())
            rows.append([problem, dim, label, p, verdict, a12(a, b), n_control, n_other, digits])
    return pd.DataFrame(rows, columns=columns)


def win_tie_loss(verdicts: pd.DataFrame) -> pd.DataFrame:
    """W/T/L per competitor from the control's point of view (W: control better), and the n/a cells
    counted apart."""
    counts = verdicts.groupby("label")["verdict"].value_counts().unstack(fill_value=0)
    pairs = (("W", "+"), ("T", "="), ("L", "-"), (NA, NA))
    return pd.DataFrame({s: counts.get(c, 0) for s, c in pairs}, index=counts.index).astype(int)


def cell_matrix(values: pd.DataFrame, statistic: Literal["mean", "median"] = "mean") -> pd.DataFrame:
    """Problems (rows, as "problem" or "problem@D" when several dimensions) x labels of each cell's mean
    or median value; a cell with fewer than ``MIN_RUNS`` finished runs is left empty (n/a)."""
    g = values.groupby(["problem", "dim", "label"], sort=False)["value"]
    m = g.agg(statistic).where(g.count() >= MIN_RUNS).unstack("label")
    if m.index.get_level_values("dim").nunique() > 1:
        m.index = [f"{p}@{d}" for p, d in m.index]
    else:
        m.index = m.index.get_level_values("problem")
    m.index.name = "problem"
    return m


def complete_rows(matrix: pd.DataFrame) -> tuple[pd.DataFrame, list[tuple[str, str]]]:
    """The rows with every cell present, and the missing (problem, label) cells that were dropped."""
    missing = [(p, c) for p in matrix.index for c in matrix.columns if pd.isna(matrix.at[p, c])]
    return matrix.dropna(axis=0, how="any"), missing


def ranks(matrix: pd.DataFrame) -> pd.DataFrame:
    """Rank of each optimizer per problem (1 = smallest mean; ties get the average rank)."""
    return matrix.rank(axis=1, method="average", ascending=True)


@dataclass
class Friedman:
    """The Friedman test over a problems x optimizers matrix (scipy's statistic, with its tie correction)."""

    mean_ranks: pd.Series
    statistic: float
    pvalue: float
    iman_davenport_f: float
    iman_davenport_p: float
    n_problems: int
    k: int
    missing: list[tuple[str, str]] = field(default_factory=list)


def friedman(matrix: pd.DataFrame) -> Friedman:
    """Friedman mean ranks, chi-square and p, and the Iman-Davenport F = (N-1) chi2 / (N(k-1) - chi2)
    with (k-1, (k-1)(N-1)) degrees of freedom. Rows with a missing cell are left out (``missing``)."""
    full, missing = complete_rows(matrix)
    N, k = full.shape
    if N < 2 or k < 3:
        raise ValueError(
            f"the Friedman test needs at least 2 complete problems and 3 optimizers (got {N}, {k})"
        )
    mean_ranks = ranks(full).mean(axis=0)
    tied_everywhere = (full.nunique(axis=1) == 1).all()
    if tied_everywhere:  # no information: scipy's tie correction would divide by zero
        chi2, p = 0.0, 1.0
    else:
        chi2, p = stats.friedmanchisquare(*[full[c].to_numpy(float) for c in full.columns])
    denom = N * (k - 1) - chi2
    F = (N - 1) * chi2 / denom if denom > 0 else float("inf")
    pF = float(stats.f.sf(F, k - 1, (k - 1) * (N - 1))) if np.isfinite(F) else 0.0
    return Friedman(mean_ranks, float(chi2), float(p), float(F), pF, N, k, missing)


def holm(p: np.ndarray) -> np.ndarray:
    """Holm's step-down adjusted p-values."""
    p = np.asarray(p, float)
    m, order = len(p), np.argsort(p)
    adj = np.maximum.accumulate(np.minimum(1.0, (m - np.arange(m)) * p[order]))
    out = np.empty(m)
    out[order] = adj
    return out


def hochberg(p: np.ndarray) -> np.ndarray:
    """Hochberg's step-up adjusted p-values."""
    p = np.asarray(p, float)
    m, order = len(p), np.argsort(p)
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    adj = np.minimum.accumulate(scaled[::-1])[::-1]
    out = np.empty(m)
    out[order] = adj
    return out


def posthoc(matrix: pd.DataFrame, control: str) -> pd.DataFrame:
    """Friedman post-hoc against the control: z = (R_i - R_0) / sqrt(k(k+1)/(6N)), two-sided normal p, and
    Holm and Hochberg adjusted p (Derrac, Garcia, Molina & Herrera 2011)."""
    full, _ = complete_rows(matrix)
    N, k = full.shape
    r = ranks(full).mean(axis=0)
    se = np.sqrt(k * (k + 1) / (6.0 * N))
    others = [c for c in full.columns if c != control]
    z = np.array([(r[c] - r[control]) / se for c in others])
    p = 2 * stats.norm.sf(np.abs(z))
    return pd.DataFrame({"z": z, "p": p, "p_holm": holm(p), "p_hochberg": hochberg(p)}, index=others)


def signed_rank(matrix: pd.DataFrame, control: str) -> pd.DataFrame:
    """Wilcoxon signed-rank over problems of each competitor against the control (on the matrix's means or
    medians), with Holm and Hochberg adjusted p over the family of the k - 1 comparisons.

    R+ sums the ranks of |d| where the control is better (smaller), R- where it is worse; zero differences
    are dropped (scipy's default). p is scipy's two-sided p (1 when every difference is zero). r is the
    matched-pairs rank-biserial correlation (R+ - R-) / (R+ + R-) (Kerby 2014): +1 the control better on
    every problem, -1 worse on every one, 0 when every difference is zero.
    """
    full, _ = complete_rows(matrix)
    rows = {}
    for c in full.columns:
        if c == control:
            continue
        d = full[c].to_numpy(float) - full[control].to_numpy(float)
        nz = d[d != 0]
        if len(nz) == 0:
            rows[c] = {"R+": 0.0, "R-": 0.0, "r": 0.0, "p": 1.0, "n": 0}
            continue
        r = stats.rankdata(np.abs(nz))
        plus, minus = float(r[nz > 0].sum()), float(r[nz < 0].sum())
        p = stats.wilcoxon(full[control], full[c]).pvalue
        rows[c] = {"R+": plus, "R-": minus, "r": (plus - minus) / (plus + minus), "p": float(p), "n": len(nz)}
    out = pd.DataFrame.from_dict(rows, orient="index", columns=["R+", "R-", "r", "p", "n"])
    out["p_holm"], out["p_hochberg"] = holm(out["p"]), hochberg(out["p"])
    return out


def signed_rank_floor(n_problems: int) -> float:
    """The smallest two-sided signed-rank p over ``n_problems`` problems (every difference of one sign, by
    the same ``wilcoxon`` call the tables use): when it is not below alpha, no comparison can be
    significant."""
    if n_problems < 1:
        return float("nan")
    return float(stats.wilcoxon(np.arange(1.0, n_problems + 1)).pvalue)


def nemenyi_cd(k: int, n_problems: int, alpha: float = ALPHA) -> float:
    """Nemenyi critical difference: q_alpha (studentized range, infinite df) / sqrt(2) * sqrt(k(k+1)/(6N))."""
    q = stats.studentized_range.ppf(1 - alpha, k, np.inf) / np.sqrt(2)
    return float(q * np.sqrt(k * (k + 1) / (6.0 * n_problems)))


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a success rate (95% by default); (nan, nan) for n = 0."""
    if n == 0:
        return float("nan"), float("nan")
    phat = successes / n
    centre = (phat + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(phat * (1 - phat) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(centre - half), float(centre + half)


def success_floor(n_control: int, n_other: int) -> float:
    """The smallest two-sided p of ``success_test`` with these run counts (one side always succeeds, the
    other never)."""
    if n_control < MIN_RUNS or n_other < MIN_RUNS:
        return float("nan")
    return float(stats.fisher_exact([[n_control, 0], [0, n_other]]).pvalue)


def success_test(control: tuple[int, int], other: tuple[int, int], alpha: float = ALPHA) -> tuple[float, str]:
    """Fisher's exact test (two-sided) of the control's success count against a competitor's, each given
    as (successes, runs): ``+`` the control succeeds significantly more often, ``-`` less often, ``=`` no
    significant difference, ``n/a`` when a side has fewer than ``MIN_RUNS`` runs."""
    (kc, nc), (ko, no) = control, other
    if nc < MIN_RUNS or no < MIN_RUNS:
        return float("nan"), NA
    p = float(stats.fisher_exact([[kc, nc - kc], [ko, no - ko]]).pvalue)
    if p >= alpha:
        return p, "="
    return p, "+" if kc / nc > ko / no else "-"
