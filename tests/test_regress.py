from pathlib import Path

import pandas as pd
import pytest

from wooedtw.cli import main as cli
from wooedtw.study.regress import check, compare

BASELINE = Path(__file__).parent / "baselines" / "ci-squat.csv"


def _summary(values):
    return pd.DataFrame([(m, f, v) for (m, f), v in values.items()],
                        columns=["method", "fraction", "mean"])


def test_compare_flags_drops_beyond_tolerance(tmp_path):
    base = _summary({("oe", 0.5): 0.80, ("oe", 1.0): 0.70, ("wooe", 1.0): 0.75})
    cur = _summary({("oe", 0.5): 0.79, ("oe", 1.0): 0.60, ("wooe", 1.0): 0.90})
    base.to_csv(tmp_path / "b.csv", index=False)
    cur.to_csv(tmp_path / "c.csv", index=False)
    t = compare(tmp_path / "c.csv", tmp_path / "b.csv", tolerance=0.02)
    assert t.set_index(["method", "fraction"])["regressed"].to_dict() == {
        ("oe", 0.5): False, ("oe", 1.0): True, ("wooe", 1.0): False}
    passed, report = check(tmp_path / "c.csv", tmp_path / "b.csv", 0.02)
    assert not passed and "1 of 3" in report and "oe" in report
    assert check(tmp_path / "c.csv", tmp_path / "b.csv", 0.2)[0]
    # a value that disappeared is a regression too
    cur.iloc[:2].to_csv(tmp_path / "c.csv", index=False)
    assert not check(tmp_path / "c.csv", tmp_path / "b.csv", 0.5)[0]


def test_baseline_passes_against_itself():
    passed, report = check(BASELINE, BASELINE, 0.0)
    assert passed, report


def test_forcing_uniform_weights_on_wooe_fails_the_check(tmp_path, capsys):
    # oe-plw is WOOE-DTW with uniform weights: put its results where wooe's belong
    base = pd.read_csv(BASELINE)
    degraded = base[base.method != "wooe"].copy()
    uniform = base[base.method == "oe-plw"].assign(method="wooe")
    pd.concat([degraded, uniform]).to_csv(tmp_path / "summary.csv", index=False)
    code = cli(["regress", str(tmp_path / "summary.csv"), str(BASELINE), "--tolerance",
                "0.01"])
    out = capsys.readouterr().out
    assert code == 1
    assert "quality regression" in out and "wooe" in out
    assert "oe-plw " not in out.split("\n", 1)[1]  # only wooe regressed


def test_accept_writes_a_new_baseline(tmp_path):
    new = tmp_path / "baseline.csv"
    assert cli(["regress", str(BASELINE), str(new), "--accept"]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(new), pd.read_csv(BASELINE))


def test_bad_input_is_exit_code_2(tmp_path, capsys):
    assert cli(["regress", str(tmp_path / "nope.csv"), str(BASELINE)]) == 2
    assert "nope.csv: missing" in capsys.readouterr().err
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    assert cli(["regress", str(tmp_path / "x.csv"), str(BASELINE)]) == 2
    with pytest.raises(ValueError, match="tolerance"):
        check(BASELINE, BASELINE, -1)
