"""The competition score: a case computed by hand, and the CEC 2017 competition's ranking from its runs."""

from __future__ import annotations

import math
import re

import pandas as pd
import pytest

from harness.errors import HarnessError
from harness.score import cell_means, competition_score
from problems import cec2017_competition as competition


def runs(data: dict[tuple[str, str, int], list[float]]) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {"label": label, "problem": problem, "dim": dim, "run": i, "value": v}
            for (label, problem, dim), values in data.items()
            for i, v in enumerate(values)
        ]
    )


# 3 labels x 2 problems x 2 dimensions, 3 runs each, weights 1 (D=10) and 2 (D=30).
#
#   cell    A runs -> mean       B runs -> mean   C runs -> mean   ranks A, B, C
#   p@10    1, 2, 3 -> 2         4, 4, 4 -> 4     2, 2, 2 -> 2     1.5, 3, 1.5   (a tie: average rank)
#   q@10    0, 6e-9, 0 -> 0      0, 0, 0 -> 0     3, 6, 3 -> 4     1.5, 1.5, 3   (6e-9 < 1e-8 counts as 0)
#   p@30    1, 2, 60 -> 21       5, 7, 6 -> 6     30 x3 -> 30      2, 1, 3       (by the mean; medians 2 < 6)
#   q@30    1, 1, 1 -> 1         3, 5, 4 -> 4     2, 2, 2 -> 2     1, 3, 2
#
#   SE: A = 1 (2 + 0) + 2 (21 + 1) = 46     B = 1 (4 + 0) + 2 (6 + 4) = 24     C = 1 (2 + 4) + 2 (30 + 2) = 70
#   SR: A = 1 (1.5 + 1.5) + 2 (2 + 1) = 9   B = 1 (3 + 1.5) + 2 (1 + 3) = 12.5
#       C = 1 (1.5 + 3) + 2 (3 + 2) = 14.5
#   Score1 = (1 - (SE - 24) / SE) 50:  A = 50 * 24/46 = 26.0869565   B = 50   C = 50 * 24/70 = 17.1428571
#   Score2 = (1 - (SR - 9) / SR) 50:   A = 50   B = 50 * 9/12.5 = 36        C = 50 * 9/14.5 = 31.0344828
#   Score: B = 86, A = 76.0869565, C = 48.1773399
HAND = {
    ("A", "p", 10): [1, 2, 3],
    ("B", "p", 10): [4, 4, 4],
    ("C", "p", 10): [2, 2, 2],
    ("A", "q", 10): [0, 6e-9, 0],
    ("B", "q", 10): [0, 0, 0],
    ("C", "q", 10): [3, 6, 3],
    ("A", "p", 30): [1, 2, 60],
    ("B", "p", 30): [5, 7, 6],
    ("C", "p", 30): [30, 30, 30],
    ("A", "q", 30): [1, 1, 1],
    ("B", "q", 30): [3, 5, 4],
    ("C", "q", 30): [2, 2, 2],
}


def test_hand_computed_case():
    s = competition_score(runs(HAND), {10: 1.0, 30: 2.0}).set_index("label")
    assert list(s.index) == ["B", "A", "C"]
    expected = {
        "A": (46, 9, 50 * 24 / 46, 50.0),
        "B": (24, 12.5, 50.0, 36.0),
        "C": (70, 14.5, 50 * 24 / 70, 50 * 9 / 14.5),
    }
    for label, (se, sr, s1, s2) in expected.items():
        row = s.loc[label]
        assert pytest.approx((se, sr), rel=1e-12) == (row.SE, row.SR)
        assert pytest.approx((s1, s2, s1 + s2), rel=1e-12) == (row.Score1, row.Score2, row.Score)
    assert s.loc["C", "Score"] == pytest.approx(48.1773399, abs=1e-7)


def test_all_zero_errors_score_the_full_fifty():
    s = competition_score(runs({("A", "p", 10): [0, 0], ("B", "p", 10): [0, 1]}), {10: 1.0})
    assert s.set_index("label")["Score1"].to_dict() == {"A": 50.0, "B": 0.0}


@pytest.mark.parametrize(
    ("data", "weights", "message"),
    [
        ({("A", "p", 10): [1.0], ("A", "p", 30): [1.0]}, {10: 1.0}, "no weight for dimension(s) 30"),
        ({("A", "p", 10): [1.0], ("A", "q", 10): [1.0], ("B", "p", 10): [1.0]}, {10: 1.0}, "B on q at D=10"),
        ({("A", "p", 10): [1.0, math.nan]}, {10: 1.0}, "A on p at D=10"),
        ({("A", "p", 10): [-1.0]}, {10: 1.0}, "negative values"),
    ],
)
def test_incomplete_or_invalid_input_is_a_one_line_error(data, weights, message):
    with pytest.raises(HarnessError, match=re.escape(message)):
        competition_score(runs(data), weights)


# The competition's final ranking: N. H. Awad, M. Z. Ali, J. J. Liang, B. Y. Qu, P. N. Suganthan, "CEC 2017
# Special Session on Single Objective Numerical Optimization: Single Bound Constrained Real-Parameter
# Numerical Optimization", slide "Ranking" (Bound-Constrained-Comparisons.pdf in
# P-N-Suganthan/CEC2017-BoundContrained, commit 2c54cad; the same numbers are data-raw/RankingCEC.csv in
# JacintoCC/rNPBST). Entry: (Score1, Score2, Score), in the ranking's order. The slide prints
# "MOS-SOCO2013" for the entry named MOS-CEC2013, and rank 7 for both IDEbestNsize and RB-IPOP-CMA-ES
# (RankingCEC.csv: 8 for RB-IPOP-CMA-ES, as its score says).
PUBLISHED = {
    "EBOwithCMAR": (5.0000e01, 4.8012e01, 9.8012e01),
    "jSO": (4.9689e01, 4.7076e01, 9.6765e01),
    "LSHADE-cnEpSin": (4.6816e01, 4.9743e01, 9.6558e01),
    "LSHADE_SPACMA": (4.6438e01, 5.0000e01, 9.6438e01),
    "DES": (4.5935e01, 4.3202e01, 8.9137e01),
    "MM_OED": (4.5956e01, 4.0116e01, 8.6073e01),
    "IDEbestNsize": (2.9850e01, 2.7679e01, 5.7529e01),
    "RB-IPOP-CMA-ES": (3.7925e00, 3.3612e01, 3.7404e01),
    "MOS-CEC2013": (1.8942e01, 1.7343e01, 3.6285e01),
    "MOS-SOCO2011": (1.1085e01, 1.9305e01, 3.0390e01),
    "PPSO": (3.9254e00, 1.7355e01, 2.1281e01),
    "DYYPO": (5.9337e-01, 1.7031e01, 1.7624e01),
    "TLBO-FL": (2.8731e-02, 1.6246e01, 1.6275e01),
}
# Recomputed (below) against published:
#
#   entry            Score1 (published)     Score2 (published)     Score (published)
#   EBOwithCMAR      50.0000 (50.000)       50.0000 (48.012)      100.0000 (98.012)
#   jSO              49.6893 (49.689)       43.0162 (47.076)       92.7055 (96.765)
#   LSHADE-cnEpSin   46.8156 (46.816)       44.7557 (49.743)       91.5713 (96.558)
#   LSHADE_SPACMA    46.4380 (46.438)       44.7368 (50.000)       91.1749 (96.438)
#   DES              45.9351 (45.935)       41.1184 (43.202)       87.0535 (89.137)
#   MM_OED           45.9563 (45.956)       36.1764 (40.116)       82.1327 (86.073)
#   IDEbestNsize     29.8496 (29.850)       26.1635 (27.679)       56.0131 (57.529)
#   MOS-CEC2013      18.9419 (18.942)       17.3469 (17.343)       36.2888 (36.285)
#   RB-IPOP-CMA-ES    3.7925 (3.7925)       32.0127 (33.612)       35.8052 (37.404)
#   MOS-SOCO2011     11.0852 (11.085)       19.1891 (19.305)       30.2743 (30.390)
#   PPSO              3.9254 (3.9254)       17.2792 (17.355)       21.2047 (21.281)
#   DYYPO             0.5934 (0.59337)      17.0820 (17.031)       17.6754 (17.624)
#   TLBO-FL           0.0287 (0.028731)     16.3361 (16.246)       16.3648 (16.275)
#
# Score1 agrees with every published value to within one unit of its 5th significant digit (most round to it
# exactly).
# Score2 does not: up to 5.3 points apart (LSHADE_SPACMA). The slide prints no sums of ranks, but its Score2
# column fixes them (PUBLISHED_SR, test below), and they are reproduced, exactly for 10 of the 13 entries, by
# a computation that is not the report's definition (test below). The Score1 match does not vouch for every
# cell: about 90% of each leading entry's SE is F30 at D=50, and 111 of its 116 cells each weigh under 0.5%.
# The ranking agrees except that RB-IPOP-CMA-ES (8th published) and MOS-CEC2013 (9th) change places, 0.48
# points apart here.
RECOMPUTED_ORDER = [
    "EBOwithCMAR",
    "jSO",
    "LSHADE-cnEpSin",
    "LSHADE_SPACMA",
    "DES",
    "MM_OED",
    "IDEbestNsize",
    "MOS-CEC2013",
    "RB-IPOP-CMA-ES",
    "MOS-SOCO2011",
    "PPSO",
    "DYYPO",
    "TLBO-FL",
]
WEIGHTS = {10: 0.1, 30: 0.2, 50: 0.3, 100: 0.4}


@pytest.fixture(scope="module")
def published_values() -> pd.DataFrame:
    final = competition.load().rename(columns={"entry": "label", "error": "value"})
    # LSHADE-cnEpSin published only per-cell statistics; the score reads nothing but each cell's mean, so
    # one value per cell, its published mean, scores it exactly as its 51 runs would
    means = competition.summary(list(competition.SUMMARY_ONLY))
    means = means.rename(columns={"entry": "label", "mean": "value"}).assign(run=0)
    values = pd.concat([final, means])[["label", "problem", "dim", "run", "value"]]
    # the organizers excluded F2 ("unstable behavior especially for higher dimensions")
    return values[values["problem"] != "cec2017-f2"]


@pytest.fixture(scope="module")
def published_score(published_values) -> pd.DataFrame:
    return competition_score(published_values, WEIGHTS).set_index("label")


def test_the_winners_are_the_published_top_four(published_score):
    assert list(published_score.index[:4]) == list(PUBLISHED)[:4]
    assert list(published_score.index) == RECOMPUTED_ORDER


def test_score1_reproduces_the_published_table(published_score):
    for entry, (score1, _, _) in PUBLISHED.items():
        last_digit = 10.0 ** (math.floor(math.log10(score1)) - 4)  # the table prints 5 significant digits
        assert published_score.loc[entry, "Score1"] == pytest.approx(score1, abs=last_digit), entry


def test_score2_differs_from_the_published_table_by_at_most_the_recorded_gap(published_score):
    # a guard on the documented discrepancy (see above), not a claim of agreement
    gaps = {e: published_score.loc[e, "Score2"] - s2 for e, (_, s2, _) in PUBLISHED.items()}
    assert max(abs(g) for g in gaps.values()) == pytest.approx(5.2632, abs=1e-4)
    assert abs(gaps["MOS-CEC2013"]) < 0.01 and abs(gaps["TLBO-FL"]) < 0.1


# The sums of ranks behind the published Score2, derived from the slide: Score2 = 50 SR_min / SR gives every
# SR up to one common factor, and weighted integer ranks (0.1, 0.2, 0.3, 0.4 times integers) put every SR
# on a grid of 0.1. SR_min = 96.6 (LSHADE_SPACMA, whose Score2 is 50) is the only value on that grid up to
# twice itself (193.2, the same solution doubled) for which the 13 SR, rounded to the grid, give back all
# 13 printed Score2 (test below); for 13 arbitrary 5-digit values the chance of a fit at any of those 1632
# grid points is about 1e-12. Their total, 2335.2, is far below the 2639 (91 per function, 29 functions)
# that average ties would give for any data.
PUBLISHED_SR = {
    "EBOwithCMAR": 100.6,
    "jSO": 102.6,
    "LSHADE-cnEpSin": 97.1,
    "LSHADE_SPACMA": 96.6,
    "DES": 111.8,
    "MM_OED": 120.4,
    "IDEbestNsize": 174.5,
    "RB-IPOP-CMA-ES": 143.7,
    "MOS-CEC2013": 278.5,
    "MOS-SOCO2011": 250.2,
    "PPSO": 278.3,
    "DYYPO": 283.6,
    "TLBO-FL": 297.3,
}


def printed(x: float) -> float:
    """x as the slide prints it: 5 significant digits."""
    return float(f"{x:.4e}")


def test_the_published_score2_fix_its_sums_of_ranks():
    score2 = {e: s2 for e, (_, s2, _) in PUBLISHED.items()}
    sr_min = min(PUBLISHED_SR.values())
    assert {e: printed(50 * sr_min / sr) for e, sr in PUBLISHED_SR.items()} == score2

    def fits(tenths: int) -> bool:
        m = tenths / 10
        return all(printed(50 * m / (round(10 * m * 50 / s2) / 10)) == s2 for s2 in score2.values())

    assert [n for n in range(300, 1932) if fits(n)] == [966]  # SR_min from 30 to 193.1


# How the published SR come out of the shipped runs: ranks with ties at the lowest rank ("1, 1, 3"), a 30th
# function in which all 13 tie at rank 1 in every dimension (+1.0, the four weights: F2 left in the table
# with its errors blanked, it seems), and every entry but EBOwithCMAR ranked among the 12 others without it,
# EBOwithCMAR among all 13: the other entries' ranks never saw EBOwithCMAR, as when a spreadsheet's rank
# range stops one column short of the last entry added. This gives the published SR of 10 entries to the
# last digit, and with Score1 the published ranking, its places 8 and 9 included. DES, MM_OED and PPSO are
# 0.5, 0.1 and 1.2 lower (better) in the published SR than here: a few cells ranked on other numbers. PPSO's
# 1.2 is 6 ranks at D=30, what it gains at F22 if its mean there, 100.0000025, counts as the plateau 100 of
# the six entries ahead of it (means at 8 significant digits do that, but then DES is 0.6 too low). With
# EBOwithCMAR in every comparison Score2 stays over 4 points off whatever the tie rule; with average ties,
# 2.6; without the F2 row, no SR is exact. None of this is the technical report's definition, which the
# harness keeps.
def organizers_sums_of_ranks(means: pd.DataFrame, leave_out: str | None) -> pd.Series:
    w = means.index.get_level_values("dim").map(WEIGHTS).to_numpy(float)[:, None]
    ranks = means.drop(columns=leave_out or []).rank(axis=1, method="min")
    if leave_out:
        ranks[leave_out] = means.rank(axis=1, method="min")[leave_out]
    return (w * ranks).sum() + 1.0


def test_the_published_ranks_left_ebowithcmar_out_of_the_others_comparisons(
    published_values, published_score
):
    means = cell_means(published_values)
    sr = organizers_sums_of_ranks(means, "EBOwithCMAR")
    gaps = {e: round(PUBLISHED_SR[e] - sr[e], 9) for e in PUBLISHED}
    assert gaps == {e: 0.0 for e in PUBLISHED} | {"DES": -0.5, "MM_OED": -0.1, "PPSO": -1.2}
    score2 = 50 * sr.min() / sr
    agree = [e for e, (_, s2, _) in PUBLISHED.items() if printed(score2[e]) == s2]
    assert len(agree) == 10 and abs(score2 - pd.Series({e: v[1] for e, v in PUBLISHED.items()})).max() < 0.2
    # and the published ranking, RB-IPOP-CMA-ES 8th and MOS-CEC2013 9th included
    total = published_score["Score1"] + score2
    assert list(total.sort_values(ascending=False).index) == list(PUBLISHED)
    sr = organizers_sums_of_ranks(means, None)  # EBOwithCMAR in every entry's comparisons
    assert max(abs(50 * sr.min() / sr[e] - s2) for e, (_, s2, _) in PUBLISHED.items()) > 4
