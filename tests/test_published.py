"""Runs made elsewhere as competitors: the CEC 2017 competition's published runs, a user's file, the score."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
from conftest import harness_cli, results, write_spec

from harness.store import Store

JSO = "jSO [CEC 2017 entry]"


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    db = tmp_path_factory.mktemp("pub") / "pub.db"
    out = harness_cli(
        "import-published", "cec2017-competition", "--store", str(db), "--entries", "jSO", "DES"
    )
    assert out.returncode == 0, out.stderr
    assert "11832 published runs of cec2017-competition" in out.stdout  # 2 entries x 29 functions x 4 D x 51
    return db


def test_published_runs_are_stored_as_runs_of_the_official_protocol(published):
    df = results(published)
    jso = df[df["label"] == JSO]
    assert len(jso) == 29 * 4 * 51 and set(df["label"]) == {JSO, "DES [CEC 2017 entry]"}
    assert "cec2017-f2" not in set(df["problem"])  # not in the suite's standard set
    assert (df["origin"] == "published").all() and (df["budget"] == 10000 * df["dim"]).all()
    assert df["checkpoints"].map(len).eq(14).all() and df["curve"].isna().all()
    row = jso[(jso["problem"] == "cec2017-f5") & (jso["dim"] == 10) & (jso["run"] == 0)].iloc[0]
    assert row["best_value"] == pytest.approx(500 + row["error"]) and row["error"] == row["checkpoints"][-1]
    # each entry's printed precision (data/README.md: jSO's files print %g's 6 digits, DES 15)
    digits = df.groupby("label")["metrics"].agg(lambda m: {d["digits"] for d in m})
    assert digits[JSO] == {6} and digits["DES [CEC 2017 entry]"] == {15}
    assert all(float(f"{e:.6g}") == e for e in jso["error"])  # as printed: 6 digits lose nothing
    again = harness_cli(
        "import-published", "cec2017-competition", "--store", str(published), "--entries", "jSO"
    )
    assert again.returncode == 0 and len(results(published)) == len(df)  # the same runs, not twice


def test_bad_names_are_one_line_errors(tmp_path):
    out = harness_cli(
        "import-published", "cec2017-competition", "--store", str(tmp_path / "x.db"), "--entries", "jso"
    )
    assert out.returncode == 2 and "no runs for entry 'jso'" in out.stderr and "jSO" in out.stderr
    out = harness_cli("import-published", "cec2071", "--store", str(tmp_path / "x.db"))
    assert out.returncode == 2 and "unknown published data set 'cec2071'" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_other_protocols_do_not_mix_with_published_runs(published, tmp_path):
    text = (
        'name = "m"\nruns = 1\nbudget = 3000\ndims = [10]\nproblems = ["cec2017-f1"]\noptimizers = ["de"]\n'
    )
    for spec_text in (text, text.replace("budget = 3000", "budget_per_dim = 10000").replace("f1", "f2")):
        path = write_spec(tmp_path / "m.toml", spec_text)
        out = harness_cli("run", str(path), "--store", str(published), "--executor", "serial")
        assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
        assert "do not mix with the published runs" in out.stderr
    # and the other way round: published runs refuse a store of other runs
    own = tmp_path / "own.db"
    path = write_spec(tmp_path / "m.toml", text)
    assert harness_cli("run", str(path), "--store", str(own), "--executor", "serial").returncode == 0
    out = harness_cli("import-published", "cec2017-competition", "--store", str(own), "--entries", "jSO")
    assert out.returncode == 2 and "runs of de on cec2017-f1 D=10 at budget 3000 do not mix" in out.stderr


def _write(path, rows):
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


ROW = {"label": "mine", "problem": "cec2017-f5", "dim": 10, "run": 0, "error": 12.5}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"problem": "cec2017-f55"}, "row 2: unknown problem 'cec2017-f55'"),
        ({"dim": 7}, "row 2: problem 'cec2017-f5' has no dimension 7 (offered: 2, 10, 20, 30, 50, 100)"),
        ({"error": -1.0}, "row 2: the final error must be a finite number >= 0, got -1.0"),
        ({"run": -2}, "row 2: 'run' must be an integer >= 0, got -2"),
        ({"checkpoints": "[1, 2, 3]"}, "row 2: checkpoints must be 14 finite errors >= 0"),
        ({"label": None, "error": 3.0}, "'label' must be a non-empty text"),
        ({"digits": 0}, "row 2: 'digits' (significant digits printed) must be 1..17, got 0"),
    ],
)
def test_an_imported_file_is_validated_with_one_line_errors(tmp_path, change, message):
    path = _write(tmp_path / "runs.csv", [{**ROW, **change}])
    out = harness_cli("import", str(path), "--store", str(tmp_path / "x.db"))
    assert out.returncode == 2 and message in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_missing_columns_duplicates_and_formats(tmp_path):
    out = harness_cli(
        "import", str(_write(tmp_path / "a.csv", [{"label": "a"}])), "--store", str(tmp_path / "x.db")
    )
    assert out.returncode == 2 and "missing column 'problem'" in out.stderr
    path = _write(tmp_path / "b.csv", [ROW, ROW])
    out = harness_cli("import", str(path), "--store", str(tmp_path / "x.db"))
    assert out.returncode == 2 and "row 3: a second row for mine on cec2017-f5 D=10 run 0" in out.stderr
    (tmp_path / "c.txt").write_text("x")
    out = harness_cli("import", str(tmp_path / "c.txt"), "--store", str(tmp_path / "x.db"))
    assert out.returncode == 2 and "reads .csv or .parquet files" in out.stderr


def test_imported_runs_are_competitors_in_the_tables(tmp_path):
    text = 'name = "i"\nruns = 3\nbudget = 1000\ndims = [10]\nproblems = ["cec2017-f1", "cec2017-f5"]\n'
    text += 'optimizers = ["de", "random-search"]\n'
    db = tmp_path / "i.db"
    out = harness_cli(
        "run", str(write_spec(tmp_path / "i.toml", text)), "--store", str(db), "--executor", "serial"
    )
    assert out.returncode == 0, out.stderr
    rows = [
        {
            **ROW,
            "problem": p,
            "run": r,
            "error": 10.0 + r,
            "budget": 1000,
            "checkpoints": json.dumps([20.0] * 13 + [10.0 + r]),
            "digits": 3,
        }
        for p in ("cec2017-f1", "cec2017-f5")
        for r in range(3)
    ]
    path = tmp_path / "mine.parquet"
    pd.DataFrame(rows).to_parquet(path)
    out = harness_cli("import", str(path), "--store", str(db))
    assert out.returncode == 0 and "6 imported runs" in out.stdout, out.stderr
    df = results(db)
    assert (df[df["label"] == "mine"]["origin"] == "imported").all()
    assert (df[df["label"] == "mine"]["metrics"] == {"digits": 3}).all()
    out = harness_cli("tables", "--store", str(db), "--out", str(tmp_path / "rep"), "--control", "mine")
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "rep" / "tables" / "cec2017-unimodal-D10.md").read_text()
    assert "| F1 | Avg | " in md and "1.100e+01" in md  # the imported runs' mean error in their column
    assert "de against mine at 3 significant digits" in md
    assert (tmp_path / "rep" / "figures" / "cec2017-f5-D10.png").exists()
    # a label that names computed runs cannot be taken by an import
    _write(tmp_path / "de.csv", [{**ROW, "label": "de", "budget": 1000}])
    out = harness_cli("import", str(tmp_path / "de.csv"), "--store", str(db))
    assert out.returncode == 2 and "label 'de' already names other runs" in out.stderr


def test_the_official_score_of_published_entries(published, tmp_path):
    out = harness_cli("score", "--store", str(published))
    assert out.returncode == 0, out.stderr
    lines = [line for line in out.stdout.splitlines() if line.startswith("| ") and "[CEC 2017 entry]" in line]
    assert [line.split(" | ")[0] for line in lines] == ["| jSO [CEC 2017 entry]", "| DES [CEC 2017 entry]"]
    assert "29 standard problems at D (weight) = 10 (0.1), 30 (0.2), 50 (0.3), 100 (0.4)" in out.stdout
    # the entry that published no runs is named as missing, since the ranks are among the scored only
    assert "Not scored, without runs here: LSHADE-cnEpSin [CEC 2017 entry] (cec2017-competition" in out.stdout
    with Store(published) as store:
        assert store.count() == 11832
    out = harness_cli("score", "--store", str(tmp_path / "none.db"))
    assert out.returncode == 2 and "no results store" in out.stderr


def test_our_runs_against_an_entrys_published_runs(tmp_path):
    """experiments/published/against_published.py: runs equal to jSO's published ones but for what its
    6 printed digits hide are no different; a shifted copy is."""
    from conftest import ROOT

    from problems.cec2017_competition import load

    jso = load(["jSO"])
    jso = jso[(jso["dim"] == 10) & jso["problem"].isin(["cec2017-f5", "cec2017-f22"])]
    mine = jso.assign(label="mine", error=jso["error"] + 4.5e-13)  # below the printed digits
    shifted = jso.assign(label="shifted", error=jso["error"] * 1.5 + 1)
    path = tmp_path / "mine.csv"
    pd.concat([mine, shifted])[["label", "problem", "dim", "run", "error"]].to_csv(path, index=False)
    db = tmp_path / "mine.db"
    assert harness_cli("import", str(path), "--store", str(db)).returncode == 0
    script = ROOT / "experiments" / "published" / "against_published.py"
    out = {}
    for label in ("mine", "shifted"):
        args = [str(db), "--label", label, "--entry", "jSO", "--alpha", "0.01"]
        run = subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        out[label] = run.stdout
    assert "D = 10: 2 of 2 functions not significantly different at alpha = 0.01" in out["mine"]
    assert "(compared at 6 significant digits)" in out["mine"] and "| F22 | 100 | 100 | 51 |" in out["mine"]
    assert "D = 10: 0 of 2 functions not significantly different" in out["shifted"]
