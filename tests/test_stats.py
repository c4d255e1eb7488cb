"""Statistics against scipy and statsmodels, and on the edge cases the spec lists."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps
from statsmodels.stats.multitest import multipletests

from harness import stats


def matrix(values, labels=None, problems=None) -> pd.DataFrame:
    values = np.asarray(values, float)
    return pd.DataFrame(
        values,
        index=problems or [f"p{i}" for i in range(values.shape[0])],
        columns=labels or [f"a{j}" for j in range(values.shape[1])],
    )


def runs(data: dict[tuple[str, str], list[float]]) -> pd.DataFrame:
    rows = []
    for (label, problem), vals in data.items():
        for i, v in enumerate(vals):
            rows.append({"label": label, "problem": problem, "dim": 10, "run": i,
                         "status": "failed" if np.isnan(v) else "ok", "value": v})  # fmt: skip
    return pd.DataFrame(rows)


@pytest.mark.parametrize("seed", range(5))
def test_friedman_matches_scipy_on_random_matrices(seed):
    m = matrix(np.random.default_rng(seed).lognormal(size=(29, 8)))
    r = stats.friedman(m)
    ref = sps.friedmanchisquare(*m.T.to_numpy())
    assert r.statistic == pytest.approx(ref.statistic, rel=1e-12) and r.pvalue == pytest.approx(
        ref.pvalue, rel=1e-9
    )
    assert r.mean_ranks.sum() == pytest.approx(8 * 9 / 2)  # 36, unlike the paper's Table 10 (29.7)
    N, k = 29, 8
    F = (N - 1) * ref.statistic / (N * (k - 1) - ref.statistic)
    assert r.iman_davenport_f == pytest.approx(F) and r.iman_davenport_p == pytest.approx(
        sps.f.sf(F, 7, 7 * 28)
    )


def test_friedman_with_ties_uses_average_ranks_and_scipys_correction():
    m = matrix(np.random.default_rng(1).integers(0, 3, size=(20, 5)))
    r = stats.friedman(m)
    np.testing.assert_allclose(
        r.mean_ranks, m.apply(sps.rankdata, axis=1, result_type="expand").mean(), rtol=1e-12
    )
    assert r.statistic == pytest.approx(sps.friedmanchisquare(*m.T.to_numpy()).statistic)


def test_friedman_survives_a_constant_column_an_all_zero_problem_and_total_ties():
    m = matrix(np.random.default_rng(2).random((10, 4)))
    m["a3"] = 5.0  # constant column: always the worst
    m.loc["p0"] = 0.0  # every algorithm reached error 0 on one problem
    r = stats.friedman(m)
    assert np.isfinite(r.statistic) and r.mean_ranks["a3"] > r.mean_ranks.drop("a3").max()
    assert r.mean_ranks.sum() == pytest.approx(10)
    flat = stats.friedman(matrix(np.zeros((6, 4))))
    assert flat.statistic == 0 and flat.pvalue == 1 and (flat.mean_ranks == 2.5).all()


def test_missing_cells_are_named_and_left_out():
    m = matrix(np.random.default_rng(3).random((8, 4)))
    m.iloc[2, 1] = np.nan
    r = stats.friedman(m)
    assert r.n_problems == 7 and r.missing == [("p2", "a1")]
    assert r.statistic == pytest.approx(sps.friedmanchisquare(*m.drop("p2").T.to_numpy()).statistic)
    assert len(stats.signed_rank(m, "a0")) == 3


def test_failed_runs_are_excluded_counted_and_never_best():
    v = runs(
        {("A", "f"): [1.0, 2.0, np.nan], ("B", "f"): [np.nan, np.nan, np.nan], ("C", "f"): [3.0, 4.0, 5.0]}
    )
    s = stats.summary(v).set_index("label")
    assert s.loc["A", "Avg"] == 1.5 and s.loc["A", "failed"] == 1 and s.loc["A", "runs"] == 2
    assert s.loc["B", "failed"] == 3 and np.isnan(s.loc["B", "Avg"])
    m = stats.cell_matrix(v)
    assert np.isnan(m.loc["f", "B"])  # a cell with only failures is missing, not ranked best
    verdicts = stats.rank_sum_verdicts(v, "C").set_index("label")
    assert verdicts.loc["B", "verdict"] == "n/a" and np.isnan(verdicts.loc["B", "p"])  # never a tie
    assert np.isnan(verdicts.loc["B", "a12"]) and verdicts.loc["A", "n_other"] == 2


def test_published_precision_is_the_precision_of_a_comparison():
    # ours end on the plateau 100 + 4.5e-13 (or a little above); the published runs printed it as %g's 100
    ours = 100 + np.array([4.5e-13, 3.1e-12, 2.2e-13, 1.0e-3, 7.7e-13, 5.0e-13, 2.0e-12, 1.2e-13])
    published = np.full(8, 100.0)
    v = runs({("ours", "f"): ours, ("pub", "f"): published})
    assert stats.rank_sum_verdicts(v, "ours").iloc[0]["verdict"] == "-"  # unrounded: a "difference"
    v["digits"] = np.where(v["label"] == "pub", 6.0, np.nan)
    row = stats.rank_sum_verdicts(v, "ours").iloc[0]
    # at 6 digits only 100.001 stays apart: one of 8 runs, no significant difference
    assert row["verdict"] == "=" and row["digits"] == 6 and row["a12"] == pytest.approx((0 + 0.5 * 7) / 8)
    assert list(stats.to_digits(np.array([123.4567891, 1.0e-3 + 1e-12, 0.0]), 6)) == [123.457, 0.001, 0.0]
    a, b = stats.at_common_precision(ours, published, np.nan)
    assert a is ours and b is published  # full precision on both sides: untouched


def test_rank_sum_matches_scipy_and_gives_the_direction():
    rng = np.random.default_rng(4)
    good, bad = rng.normal(0, 1, 30), rng.normal(3, 1, 30)
    p, v = stats.rank_sum(good, bad)
    assert p == pytest.approx(sps.mannwhitneyu(good, bad).pvalue) and v == "+"
    assert stats.rank_sum(bad, good)[1] == "-"
    assert stats.rank_sum(good, good + 1e-3 * rng.normal(size=30))[1] == "="
    assert stats.rank_sum(np.zeros(30), np.zeros(30)) == (1.0, "=")  # identical samples
    p, verdict = stats.rank_sum(np.array([1.0]), bad)  # a control with one run cannot be tested
    assert np.isnan(p) and verdict == "n/a"


def test_signed_rank_matches_scipy():
    m = matrix(np.random.default_rng(5).lognormal(size=(29, 3)))
    r = stats.signed_rank(m, "a0")
    for c in ("a1", "a2"):
        ref = sps.wilcoxon(m["a0"], m[c])
        d = m[c] - m["a0"]
        assert r.loc[c, "p"] == pytest.approx(ref.pvalue)
        assert min(r.loc[c, "R+"], r.loc[c, "R-"]) == pytest.approx(ref.statistic)
        assert r.loc[c, "R+"] + r.loc[c, "R-"] == pytest.approx(29 * 30 / 2)
        assert (r.loc[c, "R+"] > r.loc[c, "R-"]) == (np.median(d) > 0)
    same = matrix(np.ones((5, 2)))
    assert stats.signed_rank(same, "a0").loc["a1", "p"] == 1.0


@pytest.mark.parametrize("seed", range(4))
def test_holm_and_hochberg_match_statsmodels(seed):
    p = np.random.default_rng(seed).random(7) ** 3
    np.testing.assert_allclose(stats.holm(p), multipletests(p, method="holm")[1], rtol=1e-12)
    np.testing.assert_allclose(stats.hochberg(p), multipletests(p, method="simes-hochberg")[1], rtol=1e-12)


def test_posthoc_z_against_the_control():
    m = matrix(np.random.default_rng(6).random((29, 8)))
    ph = stats.posthoc(m, "a0")
    R = stats.ranks(m).mean()
    z = (R["a3"] - R["a0"]) / np.sqrt(8 * 9 / (6 * 29))
    assert ph.loc["a3", "z"] == pytest.approx(z) and ph.loc["a3", "p"] == pytest.approx(
        2 * sps.norm.sf(abs(z))
    )
    np.testing.assert_allclose(ph["p_holm"], multipletests(ph["p"], method="holm")[1])


def test_nemenyi_critical_difference_matches_the_published_table():
    # Demsar 2006, Table 5(a): q_0.05 = 3.031 for k = 8 (already divided by sqrt 2)
    assert stats.nemenyi_cd(8, 29) == pytest.approx(3.031 * np.sqrt(8 * 9 / (6 * 29)), rel=1e-3)
    assert stats.nemenyi_cd(5, 3) == pytest.approx(2.728 * np.sqrt(5 * 6 / 18), rel=1e-3)


def test_wilson_interval():
    lo, hi = stats.wilson(27, 30)
    assert lo == pytest.approx(0.7438, abs=1e-3) and hi == pytest.approx(0.9654, abs=1e-3)
    assert stats.wilson(0, 30)[0] == pytest.approx(0.0, abs=1e-12) and np.isnan(stats.wilson(0, 0)[0])


def test_win_tie_loss_counts_n_a_apart():
    v = pd.DataFrame({"label": ["B", "B", "B", "C", "C"], "verdict": ["+", "=", "+", "-", "n/a"]})
    wtl = stats.win_tie_loss(v)
    assert wtl.loc["B"].tolist() == [2, 1, 0, 0] and wtl.loc["C"].tolist() == [0, 0, 1, 1]


def test_a_control_with_one_run_is_n_a_in_verdicts_counts_and_the_cross_problem_matrix():
    v = runs(
        {
            ("A", "f"): [1.0, np.nan, np.nan],  # one finished run
            ("B", "f"): [2.0, 3.0, 4.0],
            ("C", "f"): [5.0, 6.0, 7.0],
            ("A", "g"): [1.0, 2.0, 3.0],
            ("B", "g"): [2.0, 3.0, 4.0],
            ("C", "g"): [5.0, 6.0, 7.0],
            ("A", "h"): [3.0, 2.0, 1.0],
            ("B", "h"): [4.0, 6.0, 5.0],
            ("C", "h"): [0.0, 0.5, 0.1],
        }
    )
    verdicts = stats.rank_sum_verdicts(v, "A")
    assert set(verdicts.loc[verdicts.problem == "f", "verdict"]) == {"n/a"}
    assert stats.win_tie_loss(verdicts).loc["B"].tolist() == [0, 2, 0, 1]
    for statistic in ("mean", "median"):
        m = stats.cell_matrix(v, statistic)
        assert np.isnan(m.loc["f", "A"]) and not m.loc[["g", "h"]].isna().any().any()
    assert stats.cell_matrix(v, "median").loc["h", "B"] == 5.0
    fr = stats.friedman(stats.cell_matrix(v))
    assert fr.n_problems == 2 and fr.missing == [("f", "A")]


def test_holm_and_hochberg_by_hand_and_unlike_benjamini_hochberg():
    p = np.array([0.01, 0.04, 0.03, 0.005])
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06, 0.04; Holm takes the running
    # maximum from the smallest (0.02, 0.03, 0.06, 0.06), Hochberg the running minimum from the largest
    # (0.02, 0.03, 0.04, 0.04)
    np.testing.assert_allclose(stats.holm(p), [0.03, 0.06, 0.06, 0.02], rtol=1e-12)
    np.testing.assert_allclose(stats.hochberg(p), [0.03, 0.04, 0.04, 0.02], rtol=1e-12)
    # scipy's false_discovery_control is Benjamini-Hochberg (p m / rank): another correction
    np.testing.assert_allclose(sps.false_discovery_control(p), [0.02, 0.04, 0.04, 0.02], rtol=1e-12)
    assert not np.allclose(stats.holm(p), sps.false_discovery_control(p))


def test_signed_rank_effect_size_and_adjusted_p_by_hand():
    control = [10.0, 10.0, 10.0, 10.0, 10.0]
    # differences competitor - control: 1, 2, -3, 4, 0 (dropped): ranks 1, 2, 3, 4
    m = pd.DataFrame({"c": control, "x": [11.0, 12.0, 7.0, 14.0, 10.0], "y": [20.0, 30.0, 40.0, 50.0, 60.0]})
    sr = stats.signed_rank(m, "c")
    assert sr.loc["x", "R+"] == 7 and sr.loc["x", "R-"] == 3 and sr.loc["x", "r"] == pytest.approx(0.4)
    assert sr.loc["y", "r"] == 1.0 and sr.loc["x", "n"] == 4
    assert sr.loc["x", "p"] == pytest.approx(sps.wilcoxon(m["c"], m["x"]).pvalue)
    np.testing.assert_allclose(sr["p_holm"], stats.holm(sr["p"]))
    np.testing.assert_allclose(sr["p_hochberg"], stats.hochberg(sr["p"]))
    assert stats.signed_rank(matrix(np.ones((5, 2))), "a0").loc["a1", "r"] == 0.0


def test_a12_by_hand_and_against_scipys_u():
    control, other = np.array([1.0, 2.0, 3.0]), np.array([2.0, 4.0, 5.0])
    # control below other in 7 of the 9 pairs, one tie (2, 2) counted half
    assert stats.a12(control, other) == pytest.approx(7.5 / 9)
    assert stats.a12(other, control) == pytest.approx(1 - 7.5 / 9)
    rng = np.random.default_rng(7)
    a, b = rng.integers(0, 5, 30).astype(float), rng.integers(1, 6, 25).astype(float)
    u = sps.mannwhitneyu(b, a).statistic  # pairs with b > a, ties half
    assert stats.a12(a, b) == pytest.approx(u / (30 * 25))
    assert np.isnan(stats.a12(np.array([1.0, np.nan]), b))  # one finished run: n/a


def test_rank_sum_floor_by_hand():
    # completely separated samples: the exact two-sided p is 2 / C(n1 + n2, n1)
    assert stats.rank_sum_floor(3, 3) == pytest.approx(2 / 20)  # 3 runs: never below 0.05
    assert stats.rank_sum_floor(4, 4) == pytest.approx(2 / 70)
    assert stats.rank_sum_floor(30, 30) < 1e-9
    assert np.isnan(stats.rank_sum_floor(1, 30))


def test_signed_rank_floor_by_hand():
    # every difference of one sign: the exact two-sided p is 2 / 2^N
    assert stats.signed_rank_floor(3) == pytest.approx(0.25)
    assert stats.signed_rank_floor(5) == pytest.approx(0.0625)
    assert stats.signed_rank_floor(6) == pytest.approx(0.03125)


def test_success_test_against_scipys_fisher():
    p, verdict = stats.success_test((25, 30), (5, 30))
    assert p == pytest.approx(sps.fisher_exact([[25, 5], [5, 25]]).pvalue) and verdict == "+"
    assert stats.success_test((5, 30), (25, 30))[1] == "-"
    assert stats.success_test((0, 30), (0, 30)) == (1.0, "=")
    assert stats.success_test((1, 1), (0, 30))[1] == "n/a"
    assert stats.success_floor(3, 3) == pytest.approx(0.1)  # C(6, 3) = 20 tables, two extreme ones


def test_success_counts_from_the_runs_metrics():
    rows = pd.DataFrame(
        {
            "problem": ["u"] * 4 + ["v"],
            "dim": [3] * 5,
            "label": ["a", "a", "a", "b", "a"],
            "status": ["ok", "ok", "failed", "ok", "ok"],
            "metrics": [{"success": True}, {"success": False}, None, {"success": True}, {"other": 1}],
        }
    )
    c = stats.success_counts(rows).set_index(["problem", "label"])
    assert c.loc[("u", "a"), "successes"] == 1 and c.loc[("u", "a"), "n"] == 2
    assert c.loc[("u", "b"), "successes"] == 1 and ("v", "a") not in c.index


def test_the_control_post_hoc_can_separate_what_the_cd_diagram_joins():
    # k = 8, N = 29: the control a0 ranks 1st everywhere, a1 2nd on 6 problems and 3rd on 23 (mean rank
    # 2.793, a gap of 1.793): beyond Holm's threshold (z = 1.793 / sqrt(72 / 174) = 2.79, p = 0.0053, at
    # most 7 x 0.0053 = 0.037 after adjustment) but within the Nemenyi CD (3.031 x 0.643 = 1.950)
    from harness.stats_tables import disagreements

    rows = []
    for i in range(29):
        second = i < 6
        rows.append([1, 2 if second else 3, 3 if second else 2, 4, 5, 6, 7, 8])
    m = matrix(rows)
    fr, ph = stats.friedman(m), stats.posthoc(m, "a0")
    gap = fr.mean_ranks["a1"] - fr.mean_ranks["a0"]
    assert gap == pytest.approx(81 / 29 - 1) and gap < stats.nemenyi_cd(8, 29)
    assert ph.loc["a1", "p"] == pytest.approx(2 * sps.norm.sf(gap / np.sqrt(72 / 174)))
    assert ph.loc["a1", "p_holm"] < 0.05
    assert disagreements(fr, ph, "a0") == ["a1"]
