"""The tables of statistics: per-problem summaries with the control's verdicts, Friedman ranks with the
critical difference, the pairwise comparisons against the control, and the official scores of the suites
that define one. Each function takes run-level values (``harness.stats.final_values``) and returns a
``Table``; the statistics themselves are ``harness.stats``."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from harness import registry, score, stats
from harness.errors import HarnessError
from harness.layout import row_label, slug
from harness.stats import ALPHA, NA
from harness.tables import Table, fmt, fmt_p


def floor_note(verdicts: pd.DataFrame) -> str | None:
    """Say so when the runs per cell are too few for the rank-sum test to reach alpha at all."""
    tested = verdicts[verdicts["verdict"] != NA]
    sizes = sorted(set(zip(tested["n_control"], tested["n_other"], strict=True)))
    blind = [(a, b, stats.rank_sum_floor(a, b)) for a, b in sizes]
    blind = [(a, b, p) for a, b, p in blind if p >= ALPHA]
    if not blind:
        return None
    n = sum(int(((tested["n_control"] == a) & (tested["n_other"] == b)).sum()) for a, b, _ in blind)
    sizes = "; ".join(f"{a} against {b} runs: smallest attainable p = {p:.3g}" for a, b, p in blind)
    return (
        f"Too few runs: the rank-sum test cannot reach p < {ALPHA} with these run counts ({sizes}), so "
        f"{n} of the {len(tested)} verdicts are '=' whatever the values are."
    )


def summary_table(
    name: str,
    caption: str,
    values: pd.DataFrame,
    verdicts: pd.DataFrame,
    labels: list[str],
    control: str,
    problems: list[str],
    dim: int,
    successes: pd.DataFrame | None = None,
) -> Table:
    """Per problem x {Avg, Best, Std}; best per row in bold; the control's rank-sum verdict beside Avg.
    ``verdicts``: ``stats.rank_sum_verdicts`` of the values, for these problems or more.

    Where the runs report success (``stats.success_counts``), a Success row adds each cell's success
    count with its 95% Wilson interval and Fisher's exact verdict against the control.
    """
    v = values[values["problem"].isin(problems) & (values["dim"] == dim)]
    s = stats.summary(v).set_index(["problem", "label"])
    mine = verdicts["problem"].isin(problems) & (verdicts["dim"] == dim)
    verdicts = verdicts[mine].reset_index(drop=True)
    vi = verdicts.set_index(["problem", "label"])
    succ = {}
    if successes is not None and len(successes):
        sel = successes[successes["problem"].isin(problems) & (successes["dim"] == dim)]
        succ = {(r.problem, r.label): (int(r.successes), int(r.n)) for r in sel.itertuples()}
    rows, bold, records = [], set(), []
    for problem in problems:
        for stat in ("Avg", "Best", "Std") + (("Success",) if any(k[0] == problem for k in succ) else ()):
            row = [row_label(problem) if stat == "Avg" else "", stat]
            if stat == "Success":
                ref = succ.get((problem, control), (0, 0))
                for lab in labels:
                    k, n = succ.get((problem, lab), (0, 0))
                    lo, hi = stats.wilson(k, n)
                    p, verdict = stats.success_test(ref, (k, n)) if lab != control else (np.nan, "")
                    row.append(f"{k}/{n} [{lo:.2f}, {hi:.2f}] {verdict}".rstrip() if n else NA)
                    records.append(
                        {
                            "problem": problem,
                            "dim": dim,
                            "label": lab,
                            "successes": k,
                            "success_runs": n,
                            "wilson_low": lo,
                            "wilson_high": hi,
                            "success_p": p,
                            "success_verdict": verdict or None,
                        }
                    )
                rows.append(row)
                continue
            cells = []
            for lab in labels:
                have = (problem, lab) in s.index and s.at[(problem, lab), "runs"] > 0
                c = s.at[(problem, lab), stat] if have else np.nan
                cells.append(c)
                text = fmt(c) if have else NA
                if stat == "Avg" and lab != control and (problem, lab) in vi.index:
                    text += f" {vi.at[(problem, lab), 'verdict']}"
                row.append(text)
            if stat != "Std" and not all(np.isnan(cells)):
                best = np.nanmin(cells)
                bold |= {(len(rows), 2 + j) for j, c in enumerate(cells) if c == best}
            rows.append(row)
    data = s.reset_index().merge(verdicts, on=["problem", "dim", "label"], how="left")
    data = data.astype({"n_control": "Int64", "n_other": "Int64"})
    if records:
        data = data.merge(pd.DataFrame(records), on=["problem", "dim", "label"], how="left")
    tested = int((verdicts["verdict"] != NA).sum())
    caption += f" ({control} against each: {tested} rank-sum tests at alpha = {ALPHA}, unadjusted)"
    notes = [
        f"Verdicts + / = / -: the control ({control}) is significantly better / not different / worse "
        f"(two-sided Wilcoxon rank-sum, alpha = {ALPHA} per test, not adjusted for the {tested} tests). "
        "Best Avg and Best per row in bold. The CSV adds Median, Worst, p and the Vargha-Delaney A12 "
        "(probability that a run of the control ends below one of the competitor, ties half)."
    ]
    if succ:
        notes.append(
            "Success: runs whose best solution meets the problem's own success criterion (its `success` "
            "metric), with the 95% Wilson interval and Fisher's exact verdict against the control "
            f"(two-sided, alpha = {ALPHA}; + the control succeeds significantly more often)."
        )
        pairs = {
            (succ[(p, control)][1], n)
            for (p, lab), (_, n) in succ.items()
            if lab != control and (p, control) in succ
        }
        floors = [(a, b, stats.success_floor(a, b)) for a, b in sorted(pairs)]
        blind = [f"{a} against {b} runs: smallest attainable p = {q:.3g}" for a, b, q in floors if q >= ALPHA]
        if blind:
            notes.append(
                f"Too few runs: Fisher's test cannot reach p < {ALPHA} with these run counts "
                f"({'; '.join(blind)}), so the success verdicts at these counts are '=' whatever happens."
            )
    rounded = verdicts[verdicts["digits"].notna()].groupby("label", sort=False)["digits"].min()
    if len(rounded):
        notes.append(
            "Published precision: "
            + ", ".join(
                f"{lab} against {control} at {d:.0f} significant digits" for lab, d in rounded.items()
            )
            + " (both samples rounded to the printed digits before the test and A12, so that a value both "
            "reach, e.g. 100 + 4.5e-13 against a printed 100, is a tie; Avg, Best and Std are unrounded)."
        )
    na = verdicts[verdicts["verdict"] == NA]
    if len(na):
        notes.append(
            f"n/a: fewer than {stats.MIN_RUNS} finished runs on a side, so no test (not a tie; left out of "
            "every count and cross-problem test): "
            + ", ".join(f"{row_label(p)} / {lab}" for p, lab in zip(na["problem"], na["label"], strict=True))
        )
    note = floor_note(verdicts)
    if note:
        notes.append(note)
    what = "Function" if all(row_label(p) != p for p in problems) else "Problem"
    return Table(name, caption, [what, "", *labels], rows, bold, notes, data)


def disagreements(fr: stats.Friedman, posthoc: pd.DataFrame, control: str) -> list[str]:
    """Competitors the control post-hoc (Holm) separates from the control although the CD diagram joins
    them (mean ranks closer than the Nemenyi CD)."""
    cd = stats.nemenyi_cd(fr.k, fr.n_problems)
    gap = (fr.mean_ranks - fr.mean_ranks[control]).abs()
    return [c for c in posthoc.index if posthoc.at[c, "p_holm"] < ALPHA and gap[c] <= cd]


def friedman_table(
    name: str, caption: str, matrix: pd.DataFrame, control: str
) -> tuple[Table, stats.Friedman]:
    """Mean ranks over the problems, Friedman and Iman-Davenport tests and the Nemenyi critical difference."""
    fr = stats.friedman(matrix)
    cd = stats.nemenyi_cd(fr.k, fr.n_problems)
    pairs = fr.k * (fr.k - 1) // 2
    order = fr.mean_ranks.rank(method="min").astype(int)
    gap = fr.mean_ranks - fr.mean_ranks[control]
    rows = [
        [lab, f"{fr.mean_ranks[lab]:.3f}", str(order[lab]), "" if lab == control else f"{gap[lab]:+.3f}"]
        for lab in fr.mean_ranks.sort_values().index
    ]
    notes = [
        f"Friedman chi-square = {fr.statistic:.3f}, p = {fmt_p(fr.pvalue)}; Iman-Davenport F = "
        f"{fr.iman_davenport_f:.3f} (df {fr.k - 1}, {(fr.k - 1) * (fr.n_problems - 1)}), p = "
        f"{fmt_p(fr.iman_davenport_p)}; N = {fr.n_problems} problems, k = {fr.k} optimizers; ranks of mean "
        "values, ties averaged.",
        f"Nemenyi critical difference CD = {cd:.3f} (alpha = {ALPHA}, all {pairs} pairs): two optimizers "
        "whose mean ranks differ by more than CD differ significantly; the CD diagram joins the others.",
        f"The CD diagram and the post-hoc against the control (pairwise table) answer different questions "
        f"and can disagree: the diagram controls the error over all {pairs} pairs with one studentized-range "
        f"threshold, the post-hoc tests only the {fr.k - 1} comparisons with the control, step by step "
        "(Holm, Hochberg), and so has more power: a competitor can differ significantly from the control "
        "there while the diagram joins the two.",
    ]
    ph = stats.posthoc(matrix, control)
    split = disagreements(fr, ph, control)
    if split:
        notes.append(
            "Here: " + ", ".join(split) + f" differ(s) from {control} in the Holm post-hoc but lie(s) within "
            "CD of it in the diagram."
        )
    if fr.missing:
        notes.append("Left out (n/a cells): " + ", ".join(f"{p} / {lab}" for p, lab in fr.missing))
    data = pd.DataFrame(
        {
            "label": fr.mean_ranks.index,
            "mean_rank": fr.mean_ranks.values,
            "rank": order.values,
            "rank_gap_to_control": gap.values,
        }
    ).assign(
        friedman_chi2=fr.statistic,
        friedman_p=fr.pvalue,
        iman_davenport_f=fr.iman_davenport_f,
        iman_davenport_p=fr.iman_davenport_p,
        n_problems=fr.n_problems,
        cd=cd,
        alpha=ALPHA,
    )
    caption += f" (alpha = {ALPHA}; CD over all {pairs} pairs)"
    header = ["Algorithm", "Mean rank", "Rank", f"vs {control}"]
    return Table(name, caption, header, rows, {(0, 1)}, notes, data), fr


def pairwise_table(
    name: str, caption: str, means: pd.DataFrame, medians: pd.DataFrame, verdicts: pd.DataFrame, control: str
) -> Table:
    """Per competitor: Wilcoxon signed-rank over problems on means and on medians (R+, R-, rank-biserial r,
    p with Holm and Hochberg over the k - 1 comparisons), the Friedman post-hoc, W/T/L and the median A12
    (``verdicts``: ``stats.rank_sum_verdicts`` over the same problems)."""
    sr = {"means": stats.signed_rank(means, control), "medians": stats.signed_rank(medians, control)}
    ph = stats.posthoc(means, control)
    wtl = stats.win_tie_loss(verdicts) if len(verdicts) else pd.DataFrame(columns=["W", "T", "L", NA])
    effect = verdicts.groupby("label")["a12"].median() if len(verdicts) else pd.Series(dtype=float)
    rows, records = [], []
    for lab in ph.index:
        w = wtl.loc[lab] if lab in wtl.index else pd.Series({"W": 0, "T": 0, "L": 0, NA: 0})
        counts = f"{w['W']}/{w['T']}/{w['L']}" + (f" ({w[NA]} n/a)" if w[NA] else "")
        record = {"competitor": lab}
        for basis, table in sr.items():
            t = table.loc[lab]
            first = basis == "means"
            rows.append(
                [
                    f"{control} vs {lab}" if first else "",
                    basis,
                    f"{t['R+']:.1f}",
                    f"{t['R-']:.1f}",
                    f"{t['r']:+.3f}",
                    fmt_p(t["p"]),
                    fmt_p(t["p_holm"]),
                    fmt_p(t["p_hochberg"]),
                    f"{ph.at[lab, 'z']:.3f}" if first else "",
                    fmt_p(ph.at[lab, "p"]) if first else "",
                    fmt_p(ph.at[lab, "p_holm"]) if first else "",
                    fmt_p(ph.at[lab, "p_hochberg"]) if first else "",
                    counts if first else "",
                    f"{effect.get(lab, np.nan):.3f}" if first else "",
                ]
            )
            record |= {f"{basis}_{k}": t[k] for k in ("R+", "R-", "r", "p", "p_holm", "p_hochberg", "n")}
        record |= ph.loc[lab].add_prefix("posthoc_").to_dict()
        record |= {"W": w["W"], "T": w["T"], "L": w["L"], "n/a": w[NA], "a12_median": effect.get(lab, np.nan)}
        records.append(record)
    m = len(ph.index)
    n = len(stats.complete_rows(means)[0])
    caption += f" (family: {m} comparisons per basis, alpha = {ALPHA}, Holm and Hochberg within each family)"
    notes = [
        f"Signed-rank: Wilcoxon over the N = {n} problems of each competitor's per-problem means (and, in "
        "the second row, medians) against the control's; R+ / R-: rank sums where the control is better / "
        "worse; r = (R+ - R-) / (R+ + R-), the matched-pairs rank-biserial correlation (+1: the control "
        f"better on every problem); p adjusted by Holm and Hochberg over the {m} comparisons of its basis.",
        "Post-hoc: Friedman mean ranks of the means, z against the control, p adjusted by Holm and Hochberg "
        f"over the same {m} comparisons. W/T/L: per-problem rank-sum verdicts (control better / no "
        f"difference / worse, alpha = {ALPHA}); n/a cells counted apart. A12: median over the problems of "
        "the Vargha-Delaney A12 of the control against the competitor (0.5: no effect).",
    ]
    floor = stats.signed_rank_floor(n)
    if floor >= ALPHA:
        notes.append(
            f"Too few problems: over N = {n} problems the signed-rank test cannot reach p < {ALPHA} "
            f"(smallest attainable p = {floor:.3g}); its rows show direction and size, not significance."
        )
    header = ["Comparison", "Basis", "R+", "R-", "r", "p", "p Holm", "p Hochberg"]
    header += ["z", "p post-hoc", "p Holm", "p Hochberg", "W/T/L", "A12"]
    return Table(name, caption, header, rows, set(), notes, pd.DataFrame(records))


def score_tables(values: pd.DataFrame, unscored: Mapping[str, str] | None = None) -> list[Table]:
    """The official score of each suite that defines one (``Protocol.score_weights``), over the labels whose
    runs cover the suite's standard problems at every weighted dimension; ``unscored``: labels known to be
    missing (label -> why), named under each table (``harness.published.unscored``)."""
    tables = []
    entries = {}
    for p in values["problem"].unique():
        try:
            entries[p] = registry.problem_entry(p)
        except HarnessError:  # a problem no longer registered here has no suite to score
            continue
    suites = {e.suite: e.protocol for e in entries.values() if e.protocol and e.protocol.score_weights}
    for suite, protocol in sorted(suites.items()):
        weights = dict(protocol.score_weights)
        members = {
            e.name for e in registry.suite_members(next(p for p, e in entries.items() if e.suite == suite))
        }
        v = values[values["problem"].isin(members) & values["dim"].isin(weights)]
        cells = (
            v.dropna(subset=["value"])
            .groupby("label")
            .apply(lambda g: len(set(zip(g["problem"], g["dim"], strict=True))), include_groups=False)
        )
        failed = set(v.loc[v["value"].isna(), "label"])  # the score needs every run: no n/a cells
        full = sorted(set(cells[cells == len(members) * len(weights)].index) - failed)
        if len(full) < 2:
            continue
        table = score.competition_score(v[v["label"].isin(full)], weights)
        rows = [
            [r.label, f"{r.SE:.4g}", f"{r.SR:.4g}", *(f"{x:.3f}" for x in (r.Score1, r.Score2, r.Score))]
            for r in table.itertuples()
        ]
        dims = ", ".join(f"{d} ({w:g})" for d, w in sorted(weights.items()))
        notes = [
            f"Official score of {suite} over its {len(members)} standard problems at D (weight) = {dims}: "
            "Score1 from the weighted sum of mean errors (SE), Score2 from the weighted sum of ranks of the "
            "mean errors (SR), 50 points each; errors below 1e-8 count as 0. Only labels with runs on every "
            f"problem at every one of these dimensions are scored ({len(full)} here)."
        ]
        if failed:
            notes.append(f"Not scored, for failed runs: {', '.join(sorted(failed))}.")
        if unscored:
            notes.append(
                "Not scored, without runs here: "
                + "; ".join(f"{label} ({why})" for label, why in unscored.items())
                + ". Ranks, and so Score2, are among the scored labels only."
            )
        header = ["Algorithm", "SE", "SR", "Score1", "Score2", "Score"]
        caption = f"Official score, {suite}"
        tables.append(Table(f"score-{slug(suite)}", caption, header, rows, {(0, 5)}, notes, table))
    return tables
