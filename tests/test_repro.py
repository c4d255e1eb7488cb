"""The reproducibility check: passes on this tree, names the runs that changed and by how much."""

from __future__ import annotations

import copy
import json
import re
import shutil

import pytest
from conftest import ROOT, harness_cli

from harness import registry, repro

SPEC = ROOT / "experiments" / "repro.toml"
EXPECTED = ROOT / "experiments" / "repro-expected.json"


@pytest.fixture(scope="module")
def computed():
    return repro.compute(SPEC)


def test_the_committed_expected_file_matches_this_tree(computed):
    _, rows, files = computed
    cmp = repro.compare(rows, json.loads(EXPECTED.read_text()))
    assert cmp.ok and len(cmp.exact) == len(rows) == 110, cmp.differ[:3]
    assert any(p.endswith("M_22_D10.txt") for p in files) and all(len(h) == 64 for h in files.values())


def test_a_changed_value_is_named_with_its_size_and_a_tiny_one_is_within_tolerance(computed):
    _, rows, _ = computed
    expected = json.loads(EXPECTED.read_text())
    doctored = copy.deepcopy(expected)
    target = next(r for r in doctored["runs"] if r["label"] == "pso" and r["problem"] == "cec2017-f5")
    target["best_value"] *= 1.01
    target["result_digest"] = "0" * 64
    cmp = repro.compare(rows, doctored)
    assert not cmp.ok and len(cmp.differ) == 1
    name, what = cmp.differ[0]
    assert name == "pso on cec2017-f5 D=10 run 0" and "largest relative change 0.0099" in what
    tiny = copy.deepcopy(expected)
    t = tiny["runs"][3]
    t["best_value"] *= 1 + 1e-12
    t["result_digest"] = "0" * 64
    cmp = repro.compare(rows, tiny)
    assert cmp.ok and len(cmp.close) == 1 and cmp.close[0][1] < 1e-9


def test_changing_a_default_parameter_fails_naming_the_affected_runs(tmp_path, monkeypatch):
    expected = tmp_path / "expected.json"
    shutil.copy(EXPECTED, expected)
    monkeypatch.setitem(registry.get_optimizer("de").params, "F", 0.6)
    cmp = repro.run(SPEC, expected, tmp_path / "rep")
    assert not cmp.ok
    names = sorted(n for n, _ in cmp.differ)
    assert len(names) == 10 and all(n.startswith("de on ") for n in names)
    assert all("parameters F 0.5 -> 0.6" in w for _, w in cmp.differ)
    report = (tmp_path / "rep" / "REPORT.md").read_text()
    assert "**FAIL**: 100 runs identical" in report and "de on cec2017-f12 D=10 run 1" in report


def test_the_command_exits_non_zero_and_prints_the_changed_runs(tmp_path):
    # The spec's two runs of de on F1 (the same keys, so the same runs) and their entries of the expected
    # file: the command's exits and messages without computing the whole spec twice more.
    small = tmp_path / "repro.toml"
    small.write_text(
        re.sub(r"(?m)^(problems|optimizers) = .*$", "", SPEC.read_text())
        + 'problems = ["cec2017-f1"]\noptimizers = ["de"]\n'
    )
    doctored = json.loads(EXPECTED.read_text())
    doctored["runs"] = [r for r in doctored["runs"] if r["label"] == "de" and r["problem"] == "cec2017-f1"]
    assert len(doctored["runs"]) == 2
    doctored["runs"][0]["best_value"] += 1.0
    doctored["runs"][0]["result_digest"] = "0" * 64
    path = tmp_path / "expected.json"
    path.write_text(json.dumps(doctored))
    out = harness_cli("repro", "--spec", str(small), "--expected", str(path), "--out", str(tmp_path / "rep"))
    assert out.returncode == 1 and "changed: " in out.stderr and "1 different" in out.stdout
    assert "1 runs identical, 0 within 1e-9 relative, 1 different" in out.stdout, out.stdout
    out = harness_cli("repro", "--spec", str(small), "--expected", str(tmp_path / "none.json"))
    assert out.returncode == 2 and "create it with `harness repro --update`" in out.stderr
