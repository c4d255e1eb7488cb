"""Runs of ours against the published runs of a CEC 2017 competition entry, function by function.

    python experiments/published/against_published.py STORE --label jso --entry jSO --dims 10 30 \
        --alpha 0.01 --out experiments/published/jso-vs-published-jso.md

Ours: the runs of ``--label`` in ``STORE``; theirs: the entry's 51 runs per function read with
``problems.cec2017_competition.load`` (F2 included wherever ours include it). Per function and dimension:
mean and median final error of each (the CEC rule: below 1e-8 is 0) and the two-sided rank-sum test
(``harness.stats.rank_sum_verdicts``, the report's own, ours as the control: ``+`` ours significantly
smaller, ``-`` larger, ``=`` no significant difference at ``--alpha``), both samples at the significant
digits the entry's files print (jSO 6, RB-IPOP-CMA-ES 15: ``harness.stats.at_common_precision``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from harness import stats
from harness.store import Store
from problems.cec2017_competition import DIGITS, load


def values(store_path: str, label: str, entry: str, dims: list[int]) -> pd.DataFrame:
    """Final errors of ours and the entry's, one row per run, with the entry's printed digits."""
    marks = ", ".join("?" for _ in dims)
    with Store(store_path) as store:
        ours = stats.final_values(store.runs(f"label = ? AND dim IN ({marks})", (label, *dims)))
    if ours.empty:
        raise SystemExit(f"no runs of {label!r} at D = {dims} in {store_path}")
    published = load([entry])
    theirs = published[published["dim"].isin(dims) & published["problem"].isin(set(ours["problem"]))]
    theirs = theirs.assign(
        label=f"{entry} [CEC 2017 entry]", value=theirs["error"], status="ok", digits=float(DIGITS[entry])
    )
    return pd.concat([ours, theirs[list(ours.columns)]], ignore_index=True)


def table(v: pd.DataFrame, label: str, alpha: float) -> str:
    verdicts = stats.rank_sum_verdicts(v, label, alpha).set_index(["problem", "dim"])
    theirs = verdicts["label"].iloc[0]
    lines = []
    for dim in sorted(v["dim"].unique()):
        at = verdicts.xs(dim, level="dim")
        same = int((at["verdict"] == "=").sum())
        lines += [
            f"D = {dim}: {same} of {len(at)} functions not significantly different at alpha = {alpha} "
            f"(compared at {at['digits'].min():.0f} significant digits)",
            "",
            f"| function | {label} mean | median | runs | {theirs} mean | median | runs | rank-sum p | |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for problem in sorted(at.index, key=lambda p: int(p.split("-f")[-1])):
            cell = v[(v["problem"] == problem) & (v["dim"] == dim)]
            sides = [cell[cell["label"] == lab]["value"].dropna().to_numpy() for lab in (label, theirs)]
            cells = [f"{x.mean():.6g} | {np.median(x):.6g} | {len(x)}" for x in sides]
            p, verdict = at.at[problem, "p"], at.at[problem, "verdict"]
            lines.append(f"| F{problem.split('-f')[-1]} | {cells[0]} | {cells[1]} | {p:.2g} | {verdict} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store")
    parser.add_argument("--label", required=True, help="our runs' label in the store")
    parser.add_argument("--entry", required=True, choices=sorted(DIGITS), help="the competition entry")
    parser.add_argument("--dims", type=int, nargs="+", default=[10])
    parser.add_argument("--alpha", type=float, default=stats.ALPHA)
    parser.add_argument("--out", help="also write the table to this Markdown file")
    args = parser.parse_args()
    text = table(values(args.store, args.label, args.entry, args.dims), args.label, args.alpha)
    if args.out:
        Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
