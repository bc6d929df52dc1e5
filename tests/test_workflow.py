"""The Snakemake workflow end to end on the tiny config, in temporary folders."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))
from bad_inputs import hear_ctrl_c  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "config" / "tiny.yaml"
#: tiny.yaml's own folders, beside a default run's results/ and logs/
RESULTS, LOGS = (yaml.safe_load(TINY.read_text())[k] for k in ("results", "logs"))
METHODS = {"dtw", "oe", "oe-diagonal", "oe-plw", "oe-plw-variance", "wooe"}


def snakemake(workdir, *args, configfile=TINY):
    # Targets and options first: --configfile takes every word after it.
    cmd = [sys.executable, "-m", "snakemake", *args, "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(workdir), "--cores", "2", "--configfile", str(configfile)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def run_tiny_with(tmp_path, **sections):
    """The workflow on the tiny config with some sections added or replaced."""
    cfg = yaml.safe_load(TINY.read_text())
    cfg.update(sections)
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = snakemake(tmp_path, configfile=path)
    assert res.returncode == 0, res.stderr[-3000:]


#: a default run's files, faked (a few bytes each): the tiny run beside them leaves them be
DEFAULT_RUN = {"results/squat/summary.csv": "method,fraction,mean\nwooe,1.0,0.9\n",
               "results/squat/fold-0/weights-cma.json": '{"fold": 0}',
               "logs/optimise_weights/squat/fold-0.log": "cma: iteration 300/300\n"}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """The tiny study run in a folder that already holds a (faked) default run."""
    work = tmp_path_factory.mktemp("tiny")
    for name, text in DEFAULT_RUN.items():
        (work / name).parent.mkdir(parents=True, exist_ok=True)
        (work / name).write_text(text)
    res = snakemake(work)
    assert res.returncode == 0, res.stderr[-3000:]
    return work


def test_outputs_have_the_protocol(tiny_run):
    res = tiny_run / RESULTS / "squat"
    summary = pd.read_csv(res / "summary.csv")
    assert set(summary.method) == METHODS
    fractions = yaml.safe_load(TINY.read_text())["scoring"]["fractions"]
    assert sorted(summary[summary.method == "oe"].fraction) == fractions
    assert summary[summary.method == "dtw"].fraction.tolist() == [1.0]
    assert summary["mean"].between(0, 1).all() and (summary["n"] == 3).all()
    scores = pd.read_csv(res / "scores.csv")
    folds = pd.read_csv(res / "folds.csv")
    # every recording is scored exactly in its own test fold
    merged = scores.merge(folds, on="recording", suffixes=("", "_split"))
    assert (merged.fold == merged.fold_split).all()
    assert set(scores.recording) == set(folds.recording)
    for name in ("fig2_dtw_vs_oe", "fig3_example", "fig4_oe_variants", "fig5_weights",
                 "joint_weights", "cma_convergence", "latency"):
        png = res / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(pd.read_csv(res / "figures" / f"{name}.csv")) > 0
    lat = pd.read_csv(res / "latency.csv")
    assert set(lat.measure) == {"update", "backtrace"} and (lat.median_us > 0).all()


def test_a_tiny_run_leaves_a_default_runs_results_untouched(tiny_run):
    assert (RESULTS, LOGS) != ("results", "logs")
    for name, text in DEFAULT_RUN.items():
        assert (tiny_run / name).read_text() == text, name
    assert sorted(p.name for p in (tiny_run / "results" / "squat").iterdir()) == [
        "fold-0", "summary.csv"]
    assert sorted(p.name for p in (tiny_run / "logs").iterdir()) == ["optimise_weights"]


def test_bad_config_stops_before_any_job(tmp_path):
    cfg = yaml.safe_load(TINY.read_text())
    cfg["cma"]["itrations"] = 3
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    res = snakemake(tmp_path, configfile=bad)
    assert res.returncode != 0
    assert "itrations" in res.stderr + res.stdout
    assert not (tmp_path / RESULTS).exists()
    cfg["cma"].pop("itrations")
    cfg["cma"]["seed"] = 0
    bad.write_text(yaml.safe_dump(cfg))
    res = snakemake(tmp_path, configfile=bad)
    assert res.returncode != 0 and "seed" in res.stderr + res.stdout


def test_slurm_profile_dry_run(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    res = snakemake(tmp_path, "-n", "--workflow-profile",
                    str(ROOT / "workflow" / "profiles" / "slurm"))
    assert res.returncode == 0, res.stderr[-2000:]
    assert "optimise_weights" in res.stdout


def test_interrupted_run_resumes_with_the_same_command(tiny_run, tmp_path):
    """Ctrl-C (SIGINT to the whole run) once the first CMA-ES result is written, then the
    same command again: the default workflow profile (profiles/default) reruns what the
    interruption left incomplete, and the tables are those of an uninterrupted run."""
    import os
    import signal
    import time

    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(tmp_path), "--cores", "2", "--configfile", str(TINY)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, preexec_fn=hear_ctrl_c)
    target = tmp_path / RESULTS / "squat" / "fold-0" / "weights-cma.json"
    deadline = time.monotonic() + 300
    while not target.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=120)
    assert not (tmp_path / RESULTS / "squat" / "summary.csv").exists()
    res = snakemake(tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    # the same config gives the same tables, whether the run was interrupted or not
    for table in ("scores.csv", "summary.csv", "folds.csv"):
        a = (tiny_run / RESULTS / "squat" / table).read_text()
        b = (tmp_path / RESULTS / "squat" / table).read_text()
        assert a == b, table


def test_ablation_grid_with_extensions_run(tiny_run, tmp_path):
    # in a copy of the tiny run: its data set, folds, references and weights are reused,
    # as when a user adds the extensions after a data set's run (docs/workflow.md)
    work = tmp_path / "work"
    shutil.copytree(tiny_run, work, symlinks=True)
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(work), "--cores", "2", "--configfile", str(TINY),
           str(ROOT / "config" / "extensions.yaml")]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    out = work / RESULTS / "squat"
    from wooedtw.study.scoring import EXTENSIONS, GRID, METHODS

    # the grid keeps its own tables; the protocol's stay the six methods', the same rows
    grid_summary = pd.read_csv(out / "grid" / "summary.csv")
    assert set(grid_summary.method) == set(GRID) | set(EXTENSIONS)
    protocol = pd.read_csv(out / "summary.csv")
    assert set(protocol.method) == set(METHODS)
    def rows(t):
        return t.sort_values(["method", "fraction"]).reset_index(drop=True)

    pd.testing.assert_frame_equal(rows(protocol),
                                  rows(grid_summary[grid_summary.method.isin(METHODS)]))
    grid = pd.read_csv(out / "figures" / "ablation.csv")
    assert set(grid.recursion) == {"plain", "diagonal", "plw", "plw-nm", "sym2"}
    assert (out / "fold-0" / "weights-cma-sym2.json").exists()
    errors = pd.read_csv(out / "figures" / "end_error.csv")
    assert (errors.mean_abs_error_pct >= 0).all() and len(errors) > 0
    # the extensions: their own CMA-ES weights, k references, paired against oe-cma
    turning = yaml.safe_load((out / "fold-0" / "weights-cma-turning-plw.json").read_text())
    assert len(turning["weights"]) == 2 * 19 and turning["features"] == "turning"
    refs = yaml.safe_load((out / "fold-0" / "reference.json").read_text())["references"]
    assert [len(refs[k]) for k in ("3", "5")] == [3, 5]
    paired = pd.read_csv(out / "grid" / "paired_tests.csv")
    for base in ("oe-cma", "wooe"):
        assert set(paired.loc[paired.baseline == base, "method"]) >= set(EXTENSIONS)
    ext = pd.read_csv(out / "figures" / "extensions.csv")
    assert set(ext.method) == {"oe-cma", "wooe"} | set(EXTENSIONS)
    assert ext.loc[ext.method == "oe-cma", "diff_vs_oe_cma"].item() == 0
    tempo = pd.read_csv(out / "figures" / "band_tempo.csv")
    assert set(tempo.tempo) == {0.5, 0.67, 1.0, 1.5, 2.0}
    assert set(tempo.method) == {"oe-cma", "oe-cma-band", "wooe", "wooe-band"}


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    """One run of the tiny study with the live sessions (turning followers, verdicts) and
    the assessment study: the live and the assessment tests read it."""
    work = tmp_path_factory.mktemp("live")
    run_tiny_with(work,
                  assessment={"enabled": True, "settings": {
                      "c_grid": [0.1], "personal": [1], "feedback_sample": 2}},
                  sessions={"enabled": True, "assess": True, "turning": True,
                            "monitor": {"detector": "weighted"},
                            "session": {"sets_per_action": 1}})
    return work


def test_sessions_study_run(live_run, tmp_path):
    """The live-sessions rule end to end on the tiny synthetic study: both designs are
    scored on every test subject, with the figures and their CSVs; the followers on pose
    and turning (`sessions.turning`), whose weights the workflow makes first."""
    live = live_run / RESULTS / "live"
    doc = yaml.safe_load((live_run / RESULTS / "squat" / "fold-0" /
                          "weights-cma-turning-plain.json").read_text())
    assert doc["features"] == "turning" and len(doc["weights"]) == 2 * 19
    summary = pd.read_csv(live / "summary.csv")
    assert list(summary.design) == ["detect and follow", "SPRING only"]
    assert (summary.subjects == 6).all() and (summary.repetitions > 0).all()
    for col in ("precision", "recall", "f1", "label_agreement", "ceiling_agreement"):
        assert summary[col].between(0, 1).all(), col
    subjects = pd.read_csv(live / "subjects.csv")
    assert set(subjects.onset_factor_squat) <= {0.4, 0.5, 0.6} and len(subjects) == 6
    assert (live / "figures" / "timeline.png").stat().st_size > 10_000
    assert len(pd.read_csv(live / "figures" / "timeline.csv")) > 1000
    # templates for an app, each with its threshold chosen on the training subjects' sessions
    from wooedtw.cli import main as cli
    from wooedtw.live.templates_file import load_templates

    out = tmp_path / "t.json"
    assert cli(["templates", str(live_run / RESULTS), "squat", str(out), "--fold", "1",
                "--choose-onset", "--set", "detector=weighted"]) == 0
    assert load_templates(out)[0][0].onset_factor in (0.4, 0.5, 0.6)


def test_assessment_study_run(live_run, tmp_path):
    """The assessment rules end to end on the tiny synthetic study (faulty squats made by
    the generator): every method scored, figures with their CSVs, sessions judged by the
    monitor, and `wooedtw templates --assess` on the finished study."""
    from wooedtw.cli import main as cli
    from wooedtw.live.templates_file import load_assessors, load_templates

    out = live_run / RESULTS / "assessment"
    summary = pd.read_csv(out / "summary.csv")
    assert set(summary.method) == {"assessor", "assessor-uniform", "assessor-50%",
                                   "assessor-75%", "cost-threshold", "no-alignment",
                                   "personal-k1"}
    assert summary.balanced_accuracy.between(0, 1).all()
    assert (summary[summary.method == "assessor"].n == 9 + 12).all()  # 6 subjects x 2 faulty
    for name in ("roc", "deviation", "feedback"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000
        assert len(pd.read_csv(out / "figures" / f"{name}.csv")) > 0
    gifs = sorted((out / "animations").glob("*.gif"))
    assert len(gifs) == 2 and all(g.stat().st_size > 10_000 for g in gifs)
    live = pd.read_csv(live_run / RESULTS / "live" / "summary.csv")
    assert {"correctness_accuracy", "correctness_balanced_accuracy", "judged"} <= set(live)
    results = live_run / RESULTS
    assert cli(["templates", str(results), "squat", str(tmp_path / "t.json"), "--fold", "1",
                "--assess"]) == 0
    templates, _ = load_templates(tmp_path / "t.json")
    assert set(load_assessors(tmp_path / "t.json", templates)) == {"squat"}


def test_compare_runs_pairs_recordings(tiny_run, tmp_path):
    import shutil

    from wooedtw.study.runs import compare_runs

    a = tiny_run / RESULTS
    b = tmp_path / RESULTS
    shutil.copytree(a / "squat", b / "squat")
    scores = pd.read_csv(b / "squat" / "scores.csv")
    scores.loc[scores.method == "oe", "quality"] += 0.1  # run b: oe better on every one
    scores.to_csv(b / "squat" / "scores.csv", index=False)
    comparison, references = compare_runs(a, b, ["squat"], ("x", "y"), tmp_path / "out")
    row = comparison.set_index("method")
    assert row.loc["oe", "paired_diff"] == pytest.approx(0.1)
    assert row.loc["oe", "rank_biserial"] == 1.0
    assert (row.drop("oe").paired_diff == 0).all() and (row.drop("oe").p_value == 1).all()
    assert (references.reference_x == references.reference_y).all() and len(references) == 3
    assert (tmp_path / "out" / "comparison.csv").is_file()


def test_a_refused_data_set_ends_the_run_with_its_one_line(tmp_path):
    """Bad input inside a rule (a table that is not there): the reason on the console
    and in the rule's log as one line, no Python traceback."""
    cfg = yaml.safe_load(TINY.read_text())
    cfg["actions"] = [{"name": "squat", "source": "table", "path": "nosuch.csv",
                       "frame_rate": 30}]
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = snakemake(tmp_path, "--until", "dataset", configfile=path)
    assert res.returncode != 0
    assert "error: nosuch.csv: missing" in res.stderr
    assert "Traceback" not in res.stderr
    log = (tmp_path / LOGS / "dataset" / "squat.log").read_text().strip().splitlines()
    assert log[-1] == "error: nosuch.csv: missing"


def test_publish_refuses_another_configurations_tables(tiny_run, tmp_path):
    """A run publishes its parts stamped; a run of another configuration (here another
    example fraction) refuses to replace them with one line, leaving them as they were,
    until told to with publish_overwrite."""
    import shutil

    shutil.copytree(tiny_run / RESULTS, tmp_path / RESULTS)
    res = snakemake(tmp_path, "publish")
    assert res.returncode == 0, res.stderr[-2000:]
    stamp = json.loads((tmp_path / "reports" / "squat" / "published.json").read_text())
    assert stamp["configfiles"] == ["tiny.yaml"] and len(stamp["fingerprint"]) == 16
    before = (tmp_path / "reports" / "squat" / "summary.csv").read_bytes()
    other = yaml.safe_load(TINY.read_text())
    other["figures"] = {**other.get("figures", {}), "example_fraction": 0.4}
    path = tmp_path / "other.yaml"
    path.write_text(yaml.safe_dump(other))
    res = snakemake(tmp_path, "publish", configfile=path)
    assert res.returncode != 0
    assert "error: reports: squat (made by tiny.yaml): this run (other.yaml) would replace " \
           "them" in res.stderr
    assert "Traceback" not in res.stderr
    assert (tmp_path / "reports" / "squat" / "summary.csv").read_bytes() == before
    res = snakemake(tmp_path, "publish", "--config", "publish_overwrite=True",
                    configfile=path)
    assert res.returncode == 0, res.stderr[-2000:]
    stamp = json.loads((tmp_path / "reports" / "squat" / "published.json").read_text())
    assert stamp["configfiles"] == ["other.yaml"]


#: committed folders by the kind of part that made them, and the folder of that kind in the
#: tiny runs (`tiny_run`, `live_run`); a kind is told by the tables only it publishes.
#: Not covered: the ablation grid, the continuous, recordings and counting studies (their
#: runs need real data or the grid), and tables the tiny runs do not write (UI-PRMD's
#: segments.csv, the live study's pose tables).
PART_KINDS = {"action": ({"paired_tests.csv", "latency.csv"}, "tiny_run", "squat"),
              "live": ({"timing.csv", "subjects.csv"}, "live_run", "live"),
              "assessment": ({"feedback.csv", "within_subject.csv"}, "live_run",
                             "assessment")}
#: committed tables with other columns than the code writes today, until republished
#: (the default study's squat, UI-PRMD's m01, m03 and m05 and physio-imu's are): the
#: other actions' summary.csv has no spread over CMA-ES seeds (mean_seeds, sd_seeds,
#: min_seeds, max_seeds, n_seeds); their latency.csv (and the latency figure's CSV) has
#: reference_frames for reference_length; the assessment's feedback.csv has no side and
#: motion
LATENCY_STALE = ("ui-prmd/m06", "ui-prmd/m07", "ui-prmd-kinect/m01k", "ui-prmd-kinect/m03k",
                 "ui-prmd-kinect/m05k")
STALE = {
    *(f"{part}/summary.csv"
      for part in (*LATENCY_STALE, "ui-prmd-sided/m03s", "ui-prmd-sided/m06s",
                   "ui-prmd-sided/m07s")),
    *(f"{part}/{table}" for part in LATENCY_STALE
      for table in ("latency.csv", "figures/latency.csv")),
    "assessment-squat/feedback.csv", "ui-prmd/assessment/feedback.csv",
    "ui-prmd-kinect/assessment-kinect/feedback.csv",
}


def committed_tables():
    """(kind, committed table relative to reports/) for every committed table of a part
    whose kind the tiny runs make."""
    reports = ROOT / "reports"
    out = []
    for stamp in sorted(reports.rglob("published.json")):
        part = stamp.parent
        names = {p.name for p in part.iterdir()}
        kind = next((k for k, (tables, _, _) in PART_KINDS.items() if tables <= names),
                    None)
        if kind is None or part.relative_to(reports).parts[0] == "ablation":
            continue
        out += [(kind, f.relative_to(reports).as_posix()) for f in sorted(part.rglob("*.csv"))]
    return out


@pytest.mark.parametrize("kind, table", [
    pytest.param(k, t, marks=pytest.mark.xfail(reason="republished by the lead", strict=True))
    if t in STALE else (k, t) for k, t in committed_tables()])
def test_committed_tables_have_the_columns_the_code_writes(kind, table, request):
    _, fixture, folder = PART_KINDS[kind]
    part = Path(table).parts
    committed = ROOT / "reports" / table
    # the part's folder is the one holding published.json; the table's path inside it
    top = next(i for i in range(len(part), 0, -1)
               if (ROOT / "reports" / Path(*part[:i]) / "published.json").is_file())
    written = request.getfixturevalue(fixture) / RESULTS / folder / Path(*part[top:])
    if not written.is_file():
        pytest.skip(f"the tiny runs do not write {Path(*part[top:])}")
    have = list(pd.read_csv(committed, nrows=0).columns)
    want = list(pd.read_csv(written, nrows=0).columns)
    # columns named by an action (onset_factor_squat, "squat: balanced accuracy / ROC
    # AUC"): the committed part's own actions stand where the tiny run's squat is
    named = {c: re.compile(re.escape(c).replace("squat", "[A-Za-z0-9-]+") + "$")
             for c in want if "squat" in c}
    only_written = [c for c in want if c not in have
                    and not (c in named and any(named[c].match(h) for h in have))]
    only_committed = [c for c in have if c not in want
                      and not any(p.match(c) for p in named.values())]
    assert not only_written and not only_committed, (f"only committed: {only_committed}, "
                                                     f"only written: {only_written}")
