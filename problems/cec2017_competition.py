"""The published runs of the 13 entries of the CEC 2017 bound-constrained competition, as shipped data.

``load`` reads ``data/cec2017_competition.parquet``: one row per run (``entry``, ``problem`` as
``cec2017-f<k>`` in the organizers' numbering F1..F30, F2 included, ``dim``, ``run`` 0..50, ``checkpoints``:
the 14 errors at 0.01, 0.02, 0.03, 0.05, 0.1, 0.2, ..., 1.0 of 10000 x D evaluations, ``error``: the last
one), errors below 1e-8 stored as 0. LSHADE-cnEpSin published only the best, worst, median, mean and std of
its final errors, not its runs: ``summary`` gives those statistics for every entry (computed from the runs,
or as published for LSHADE-cnEpSin). Provenance, layouts and the conversion: ``data/README.md``.

Both files are checked against the SHA-256 digests recorded here before they are read, so an edited or
truncated file is an error, never silently different numbers.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

import pandas as pd

from harness.errors import HarnessError
from harness.published import PublishedRuns

DATA = Path(__file__).resolve().parent / "data"
RUNS_FILE = DATA / "cec2017_competition.parquet"
SUMMARY_FILE = DATA / "cec2017_competition_summary.parquet"
SHA256 = "c8f50bab75b51a47a3bd53551b160cdded6c6c91b15d5f824af755613adfe3ad"
SUMMARY_SHA256 = "c330ca80bf8d707552ecafcd862c570c916a98801c7ce37304c7284aec4ed26c"

# In the order of the competition's final ranking (Awad et al., "Bound-Constrained-Comparisons.pdf").
ENTRIES = (
    "EBOwithCMAR",
    "jSO",
    "LSHADE-cnEpSin",
    "LSHADE_SPACMA",
    "DES",
    "MM_OED",
    "IDEbestNsize",
    "RB-IPOP-CMA-ES",
    "MOS-CEC2013",
    "MOS-SOCO2011",
    "PPSO",
    "DYYPO",
    "TLBO-FL",
)
# The significant digits each entry's result files print (data/README.md); a double's 17 is left out.
DIGITS = {
    "EBOwithCMAR": 8,
    "jSO": 6,
    "LSHADE_SPACMA": 8,
    "DES": 15,
    "MM_OED": 8,
    "IDEbestNsize": 6,
    "RB-IPOP-CMA-ES": 15,
    "PPSO": 9,
    "DYYPO": 8,
    "TLBO-FL": 8,
    "MOS-SOCO2011": 3,
    "MOS-CEC2013": 3,
}
SUMMARY_ONLY = ("LSHADE-cnEpSin",)  # entries whose runs were never published, only their summary
RUN_ENTRIES = tuple(e for e in ENTRIES if e not in SUMMARY_ONLY)
STATISTICS = ("best", "worst", "median", "mean", "std")


@cache
def _read(path: Path, sha256: str) -> pd.DataFrame:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise HarnessError(f"cannot read {path}: {exc.strerror}") from None
    digest = hashlib.sha256(data).hexdigest()
    if digest != sha256:
        raise HarnessError(f"{path.name} has SHA-256 {digest}, expected {sha256}: the file was changed")
    return pd.read_parquet(path)


def _check_entries(entries: list[str] | None, valid: tuple[str, ...], what: str) -> list[str]:
    if entries is None:
        return list(valid)
    for e in entries:
        if e not in valid:
            hint = " (it published only a summary: see summary())" if e in SUMMARY_ONLY else ""
            raise HarnessError(f"no {what} for entry {e!r}{hint}; valid: {', '.join(valid)}")
    return list(entries)


def load(entries: list[str] | None = None) -> pd.DataFrame:
    """One row per published run of the given entries (default: every entry with runs, RUN_ENTRIES)."""
    chosen = _check_entries(entries, RUN_ENTRIES, "runs")
    runs = _read(RUNS_FILE, SHA256)
    return runs[runs["entry"].isin(chosen)].reset_index(drop=True)


def summary(entries: list[str] | None = None) -> pd.DataFrame:
    """Best, worst, median, mean and std of the final error per (entry, problem, dim), with ``source``
    "runs" (computed from the shipped runs; std with ddof=1) or "published" (the entry's own summary table,
    as it gives them)."""
    chosen = _check_entries(entries, ENTRIES, "data")
    parts = []
    with_runs = [e for e in chosen if e in RUN_ENTRIES]
    if with_runs:
        g = load(with_runs).groupby(["entry", "problem", "dim"], sort=False)["error"]
        stats = pd.DataFrame(
            {
                "best": g.min(),
                "worst": g.max(),
                "median": g.median(),
                "mean": g.mean(),
                "std": g.std(ddof=1),
            }
        ).reset_index()
        parts.append(stats.assign(source="runs"))
    published = _read(SUMMARY_FILE, SUMMARY_SHA256)
    parts.append(published[published["entry"].isin(chosen)].assign(source="published"))
    return pd.concat(parts, ignore_index=True)


def published() -> PublishedRuns:
    """The ``harness.published`` entry: every entry with runs, as ``<entry> [CEC 2017 entry]``."""
    return PublishedRuns(
        name="cec2017-competition",
        description="the 51 runs per function and dimension of the CEC 2017 competition's entries",
        entries=RUN_ENTRIES,
        label_suffix="[CEC 2017 entry]",
        load=load,
        sha256=SHA256,
        digits=DIGITS,
        summary_only=SUMMARY_ONLY,
    )
