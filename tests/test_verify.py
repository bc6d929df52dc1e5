"""`wooedtw verify`: a run's tables against published ones, cell by cell."""

import shutil
from pathlib import Path

import pandas as pd
import pytest

from wooedtw.cli import main as cli
from wooedtw.study.verify import DIFFERS, EXACT, WITHIN_SPREAD, verify

SUMMARY = """method,fraction,mean,std,n,mean_recordings
dtw,1.0,0.78,0.02,5,0.77
oe,0.5,0.91,0.05,5,0.90
"""
#: a CMA-ES table with the spread of its fold mean over seeds
SEEDED = """method,fraction,mean,std,n,sd_seeds,n_seeds
oe,0.5,0.91,0.05,5,,1
wooe,0.5,0.95,0.03,5,0.01,5
"""
LATENCY = "measure,fraction,reference_frames,median_us,n,fold\nupdate,0.2,350,10.5,60,0\n"
LIVE = "subjects,f1,onset_delay_ms_median,us_per_frame_median,design\n6,0.9,266.7,17.2,a\n"


@pytest.fixture
def published(tmp_path):
    """A published folder: tables, a figure with its CSV, timings and the records."""
    top = tmp_path / "reports" / "squat"
    (top / "figures").mkdir(parents=True)
    (top / "summary.csv").write_text(SUMMARY)
    (top / "seeded.csv").write_text(SEEDED)
    (top / "live.csv").write_text(LIVE)
    (top / "latency.csv").write_text(LATENCY)
    (top / "figures" / "fig2.csv").write_text("fraction,quality\n0.5,0.9\n1.0,0.8\n")
    (top / "figures" / "fig2.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (top / "published.json").write_text('{"fingerprint": "a"}\n')
    (top / "provenance.json").write_text('{"cpu": {"model": "one"}}\n')
    return top


def run_of(published, tmp_path) -> Path:
    """A run's folder with the same tables, other timings and records, and more files."""
    run = tmp_path / "results" / "squat"
    shutil.copytree(published, run)
    (run / "latency.csv").write_text(LATENCY.replace("10.5", "99.1"))
    (run / "live.csv").write_text(LIVE.replace("17.2", "3.4"))
    (run / "provenance.json").write_text('{"cpu": {"model": "another"}}\n')
    (run / "figures" / "fig2.png").write_bytes(b"\x89PNG\r\n\x1a\nother")
    (run / "scores.csv").write_text("recording,quality\nr1,0.5\n")  # not published
    return run


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_the_same_tables_agree_exactly_bar_timings_figures_and_records(published, tmp_path,
                                                                       capsys):
    run = run_of(published, tmp_path)
    assert cli(["verify", str(run), str(published)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1] == "agrees exactly"
    assert "agree exactly (4): figures/fig2.csv, live.csv, seeded.csv, summary.csv" in out
    # the timings are listed as timings, the figure as skipped, the extra table as extra
    assert "timings (machine-dependent, not compared) (2): latency.csv, " \
           "live.csv [us_per_frame_median]" in out
    assert "figures skipped, their CSVs compared (1): figures/fig2.png" in out
    assert "only in the run, not published (not compared) (1): scores.csv" in out
    assert "provenance.json" not in out and "published.json" not in out
    result = verify(run, published)
    assert {t.status for t in result.tables} == {EXACT}
    assert sum(t.exact for t in result.tables) == 12 + 14 + 4 + 4


def test_a_changed_cell_is_named_by_file_row_and_column(published, tmp_path, capsys):
    run = run_of(published, tmp_path)
    edit(run / "summary.csv", "0.91,0.05", "0.92,0.05")
    edit(run / "live.csv", "266.7", "300.0")  # a delay of the stream, not a timing
    assert cli(["verify", str(run), str(published)]) == 1
    out = capsys.readouterr().out
    assert "differ (2), each with its first difference:" in out
    assert "  live.csv (1 cell): row 1 (design=a), column onset_delay_ms_median: published " \
           "266.7, run 300.0" in out
    assert "  summary.csv (1 cell): row 2 (method=oe, fraction=0.5), column mean: " \
           "published 0.91, run 0.92" in out
    assert out.splitlines()[-1] == "does not agree"


def test_numbers_written_differently_agree_and_rows_pair_by_their_keys(published, tmp_path):
    run = run_of(published, tmp_path)
    lines = SUMMARY.splitlines()
    (run / "summary.csv").write_text("\n".join([lines[0], lines[2], lines[1]]).replace(
        "0.78", "0.780") + "\n")
    assert verify(run, published).agrees


def test_within_the_seed_spread_is_two_sds_of_the_mean(published, tmp_path, capsys):
    run = run_of(published, tmp_path)
    edit(run / "seeded.csv", "wooe,0.5,0.95", "wooe,0.5,0.969")  # 0.019 <= 2 x 0.01
    assert cli(["verify", str(run), str(published)]) == 0
    out = capsys.readouterr().out
    assert "agree within the seed spread, |run - published| <= 2 x sd_seeds (1): " \
           "seeded.csv (1 cell)" in out
    assert out.splitlines()[-1] == "agrees, within the seed spread"
    (table,) = [t for t in verify(run, published).tables if t.file == "seeded.csv"]
    assert table.status == WITHIN_SPREAD and table.within_spread == 1

    edit(run / "seeded.csv", "0.969", "0.971")  # beyond two sds
    (table,) = [t for t in verify(run, published).tables if t.file == "seeded.csv"]
    assert table.status == DIFFERS and table.differences[0].column == "mean"
    # a row without its sd over seeds, and other columns, are held to exact
    run2 = run_of(published, tmp_path / "2")
    edit(run2 / "seeded.csv", "oe,0.5,0.91,0.05", "oe,0.5,0.911,0.051")
    (table,) = [t for t in verify(run2, published).tables if t.file == "seeded.csv"]
    assert [(d.column, d.got) for d in table.differences] == [("mean", "0.911"),
                                                              ("std", "0.051")]


def test_missing_tables_columns_and_rows_do_not_agree(published, tmp_path, capsys):
    run = run_of(published, tmp_path)
    (run / "figures" / "fig2.csv").unlink()
    edit(run / "summary.csv", "mean_recordings", "mean_of_recordings")
    edit(run / "seeded.csv", "wooe,0.5,0.95,0.03,5,0.01,5\n", "")
    assert cli(["verify", str(run), str(published)]) == 1
    out = capsys.readouterr().out
    assert "missing from the run (1): figures/fig2.csv" in out
    assert "summary.csv: columns only published: mean_recordings; columns only " \
           "in the run: mean_of_recordings" in out
    assert "seeded.csv: 1 rows only published, 0 only in the run" in out


@pytest.mark.parametrize("args, said", [
    (["{tmp}/absent", "{pub}"], "absent: not a folder (RESULTS)"),
    (["{run}", "{tmp}/absent"], "absent: not a folder (REPORTS)"),
    (["{run}", "{tmp}/empty"], "empty: no CSV or JSON table to compare (REPORTS)"),
    (["{run}", "{pub}", "--show", "-1"], "--show: must be 0 or more, got -1"),
])
def test_bad_arguments_end_in_one_line(published, tmp_path, capsys, args, said):
    run = run_of(published, tmp_path)
    (tmp_path / "empty").mkdir()
    argv = [a.format(tmp=tmp_path, pub=published, run=run) for a in args]
    assert cli(["verify", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and said in err


def test_an_unreadable_table_is_named(published, tmp_path, capsys):
    run = run_of(published, tmp_path)
    (run / "summary.csv").write_bytes(b"\xff\xfe\x00bad")
    assert cli(["verify", str(run), str(published)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "summary.csv: not a readable table" in err


def test_a_column_of_its_own_sd_over_seeds_covers_that_column():
    from wooedtw.study.verify import compare_tables

    pub = pd.DataFrame({"method": ["wooe"], "f1": ["0.90"], "f1_sd_seeds": ["0.01"],
                        "recall": ["0.80"]}, dtype=str)
    run = pub.assign(f1="0.915")
    assert compare_tables(pub, run).status == WITHIN_SPREAD
    assert compare_tables(pub, run.assign(recall="0.801")).differences[0].column == "recall"


def test_the_headline_mean_over_fractions_has_its_sd_over_seeds():
    from wooedtw.study.verify import compare_tables

    pub = pd.DataFrame({"method": ["wooe"], "mean over fractions": ["0.801"],
                        "sd over folds": ["0.04"], "sd over seeds": ["0.005"]}, dtype=str)
    assert compare_tables(pub, pub.assign(**{"mean over fractions": "0.81"})).status \
        == WITHIN_SPREAD
    assert compare_tables(pub, pub.assign(**{"mean over fractions": "0.812"})).status \
        == DIFFERS
