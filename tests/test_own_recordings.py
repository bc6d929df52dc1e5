"""Anyone's own recordings by commands and config: readers behind one interface,
annotation tables, the continuous route for every format, templates from one's own
executions, the monitor at the end of its input (the walk of docs/own-recordings.md and
the CMU sessions' figures: tests/test_docs.py)."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wooedtw.cli import FORMATS
from wooedtw.cli import main as cli
from wooedtw.data.annotations import AnnotationFormat, annotations_of, read_table
from wooedtw.data.readers import READERS, ReadOptions, reader, source_files
from wooedtw.data.readers.base import subject_of
from wooedtw.data.synth_imu import write_recordings
from wooedtw.data.takes import take_id

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu-mocap6-s13"
needs_cmu = pytest.mark.skipif(not (CMU / "amc").is_dir(),
                               reason=f"CMU mocap6 data not found at {CMU}")
#: the walk's counts-to-SI options, as the doc gives them
IMU = ["--frame-rate", "24", "--option", "acc_unit=counts", "--option",
       "acc_factor=0.00059855", "--option", "gyr_unit=counts", "--option",
       "gyr_factor=0.00013323"]


def test_every_format_is_registered_once_and_named_by_the_cli():
    assert tuple(READERS) == FORMATS
    for name, r in READERS.items():
        assert r.name == name and r.summary and r.suffixes
    with pytest.raises(ValueError, match="is not one of ui-prmd, c3d"):
        reader("mp4")


@pytest.mark.parametrize("subject, rel, expected", [
    ("13", "13_29.amc", "13_29"),  # the name starts with its subject: not repeated
    ("p1", "rec.csv", "p1_rec"),
    ("p1", "p1/day 2/rec.csv.gz", "p1_day_2_rec"),  # a sub-folder of the subject
    ("", "take.bvh", "take")])
def test_take_ids_name_subject_and_file(subject, rel, expected):
    assert take_id(subject, rel) == expected


def test_two_ingests_of_files_with_one_name_get_ids_apart(tmp_path):
    """The same file name in two subjects' folders, or of two subjects named by option,
    gives two ids (before, every ingest named its first recording s0_00)."""
    write_recordings(tmp_path / "a", subjects=("p1",), sessions=("s1",))
    a = reader("imu-table").takes(tmp_path / "a" / "recordings", ReadOptions(
        frame_rate=24, subject="alice"))
    b = reader("imu-table").takes(tmp_path / "a" / "recordings", ReadOptions(
        frame_rate=24, subject="bob"))
    assert [t.id for t in a] == ["alice_p1_s1"] and [t.id for t in b] == ["bob_p1_s1"]


def test_a_manifest_names_files_subjects_and_rates(tmp_path):
    write_recordings(tmp_path, subjects=("p1", "p2"), sessions=("s1",))
    (tmp_path / "list.csv").write_text("path,subject,frame_rate\nrecordings/p1_s1.csv,ann,24\n"
                                       "recordings/p2_s1.csv,ben,25\n")
    files = source_files(tmp_path / "list.csv", (".csv",), "imu-table")
    assert [(f.subject, f.frame_rate) for f in files] == [("ann", 24.0), ("ben", 25.0)]
    takes = reader("imu-table").takes(tmp_path / "list.csv")
    assert [(t.subject, t.frame_rate) for t in takes] == [("ann", 24.0), ("ben", 25.0)]
    (tmp_path / "bad.csv").write_text("path,frame_rate\nrecordings/p1_s1.csv,fast\n")
    with pytest.raises(ValueError, match=r"bad.csv: row 2: frame_rate 'fast'"):
        source_files(tmp_path / "bad.csv", (".csv",), "imu-table")


def test_the_subject_rule_is_the_same_for_every_format():
    from wooedtw.data.readers.base import SourceFile

    opts = ReadOptions()
    assert subject_of(SourceFile(Path("x/s07_squat.c3d"), "s07_squat.c3d"), opts) == "s07"
    assert subject_of(SourceFile(Path("x/ann/t1.c3d"), "ann/t1.c3d"), opts) == "ann"
    assert subject_of(SourceFile(Path("x/13_29.amc"), "13_29.amc"), opts, "13") == "13"
    assert subject_of(SourceFile(Path("x/a.c3d"), "a.c3d", "zoe"), opts) == "zoe"
    assert subject_of(SourceFile(Path("x/a.c3d"), "a.c3d"), ReadOptions(subject="k")) == "k"


def _table(tmp_path, text):
    path = tmp_path / "ann.csv"
    path.write_text(text)
    return path, read_table(path)


def test_a_label_past_the_end_is_clipped_with_a_warning_saying_by_how_much(tmp_path):
    path, table = _table(tmp_path, "start,end,label\n10,50,a\n80,111,a\n")
    said = []
    n = annotations_of(path, table, 100, 25.0, warn=said.append)
    assert n.last.tolist() == [49, 99]
    assert said and "by up to 11 frames" in said[0] and "clipped" in said[0]
    path, table = _table(tmp_path, "start,end,label\n10,50,a\n80,200,a\n")
    with pytest.raises(ValueError, match=r"row 3 ends 100 frames past .* max_past_end_s"):
        annotations_of(path, table, 100, 25.0)


@pytest.mark.parametrize("text, message", [
    ("start,end,label\n10,50,\n", r"row 2: label is blank"),
    ("start,end,label\n10,5x,a\n", r"row 2: end '5x' is not a whole frame number"),
    ("start,end,label\n50,10,a\n", r"row 2 ends before it starts"),
    ("start,end,label\n100,110,a\n", r"row 2 starts at frame 100, past"),
    ("start,end,label\n0,50,a\n20,60,a\n", r"overlap by 30 frames"),
    ("start,end,label,side\n0,50,a,up\n", r"side 'up' is not left or right"),
    ("begin,stop,label\n0,50,a\n", r"needs columns start and end"),
    ("start_s,end_s,label\n1,inf,a\n", r"end_s 'inf' is not a time in seconds")])
def test_a_bad_annotation_table_is_one_line_naming_file_and_row(tmp_path, text, message):
    path, table = _table(tmp_path, text)
    with pytest.raises(ValueError, match=message) as err:
        annotations_of(path, table, 100, 25.0)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 400), st.integers(1, 60)), min_size=1, max_size=8),
       st.sampled_from([0, 1]), st.sampled_from(["exclusive", "inclusive"]))
def test_generated_tables_give_executions_in_the_recording_or_one_line(rows, base, end):
    """Any table of whole numbers: executions in time order inside the recording, none
    overlapping the next, or one ValueError; never anything else."""
    path = Path("generated.csv")
    table = pd.DataFrame({"start": [str(a + base) for a, _ in rows],
                          "end": [str(a + n + base) for a, n in rows],
                          "label": ["x"] * len(rows)})
    fmt = AnnotationFormat(first_frame=base, end=end)
    try:
        notes = annotations_of(path, table, 300, 25.0, fmt)
    except ValueError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)
        return
    assert (np.diff(notes.first) >= 0).all() and (notes.last >= notes.first).all()
    assert notes.last.max() <= 299 and notes.first.min() >= 0
    assert (notes.last[:-1] < notes.first[1:]).all()


def test_labels_in_seconds_go_by_the_time_stamps(tmp_path):
    """Jittery stamps: a label's seconds find the frames of those stamps, not rate x
    seconds (which drifts)."""
    path, table = _table(tmp_path, "start_s,end_s,label\n2.0,3.0,a\n")
    times = np.cumsum(np.r_[0, np.full(99, 0.05)])  # 20 Hz stamps ...
    n = annotations_of(path, table, 100, 25.0, times=times)  # ... said to be 25 Hz
    assert (n.first[0], n.last[0]) == (40, 59)


def test_the_monitor_reports_the_repetition_in_progress_at_the_end(tmp_path, capsys):
    """`wooedtw monitor` on a stream cut in the middle of a repetition: its last line is
    that repetition, complete false (the API's finish())."""
    write_recordings(tmp_path, subjects=("p1",))
    w = tmp_path
    assert cli(["ingest", "--format", "imu-table", str(w / "recordings"), str(w / "in"),
                "--annotations", str(w / "labels"), *IMU]) == 0
    assert cli(["templates-from", str(w / "in"), str(w / "t.json"), "--recordings",
                "p1_s1"]) == 0
    labels = pd.read_csv(w / "labels" / "p1_s2.csv")
    cut_at = labels.start_s[7] + 0.4 * (labels.end_s[7] - labels.start_s[7])
    rec = pd.read_csv(w / "recordings" / "p1_s2.csv")
    rec[rec.time <= cut_at].to_csv(w / "cut.csv", index=False)
    capsys.readouterr()
    assert cli(["monitor", str(w / "t.json"), str(w / "cut.csv"), "--format", "imu-table",
                *IMU]) == 0
    last = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert last["event"] == "repetition" and last["complete"] is False


def test_consistency_weights_keep_what_moves_alike_and_drop_what_does_not():
    """A joint that moves the same way in every execution keeps its weight, one that
    moves differently each time loses most of it, one that never moves gets none."""
    from wooedtw.data.recording import Dataset, Recording
    from wooedtw.data.rotations import euler_to_wxyz
    from wooedtw.live.own import own_templates

    rng = np.random.default_rng(3)
    recs = []
    for k in range(5):
        t = np.linspace(0, np.pi, 80)
        ang = np.zeros((80, 3, 3))
        ang[:, 0, 0] = 60 * np.sin(t) ** 2  # the same movement each time
        ang[:, 1, 1] = rng.uniform(-40, 40) * np.sin(t * rng.uniform(1, 3))  # differs
        q = euler_to_wxyz(ang, "XYZ")
        seg = np.minimum(np.arange(80) * 5 // 80, 4)
        recs.append(Recording(f"r_{k:03d}", q, seg, "s", 50.0))
    ds = Dataset("move", ("same", "varies", "still"), tuple("abcde"), tuple(recs))
    (t,) = own_templates({"move": ds})
    w = t.weights
    assert w[0] > 3 * w[1] and w[2] == 0 and t.detector_weights is not None
    said = []
    own_templates({"move": ds.subset(["r_000"])}, warn=said.append)
    assert any("never move" in x and "(still)" in x for x in said)
    assert any("only execution" in x and "cost scale 1.0" in x for x in said)


@needs_cmu
def test_cmu_repetitions_inside_the_labelled_segments(tmp_path, capsys):
    signals = tmp_path / "signals.yaml"
    signals.write_text("Squat: {preset: root height}\n"
                       "KneeRaise: {markers: [lfemur], axis: y, direction: rise, side: "
                       "either}\nJumpJack: {markers: [lhand, rhand], axis: y, direction: "
                       "rise}\n")
    assert cli(["repetitions", "--format", "asf-amc", str(CMU / "amc"),
                str(CMU / "labels" / "segments.csv"), str(tmp_path / "reps.csv"),
                "--signals", str(signals), "--first-frame", "1", "--end", "inclusive",
                "--columns", "recording=sequence", "label=action",
                "start=first_frame_120fps", "end=last_frame_120fps"]) == 0
    reps = pd.read_csv(tmp_path / "reps.csv", keep_default_na=False)
    assert reps.groupby("label").size().to_dict() == {"JumpJack": 6, "KneeRaise": 14,
                                                      "Squat": 4}
    knees = reps[reps.label == "KneeRaise"]
    assert knees.side.value_counts().to_dict() == {"left": 7, "right": 7}
    # alternating legs: no two raises of one side in a row but in 13_31 (r, r)
    assert (knees.groupby("recording").side.apply(lambda s: (s.values[1:] == s.values[:-1])
                                                  .sum()).to_dict()
            == {"13_29": 0, "13_30": 0, "13_31": 1})


def test_a_workflow_source_of_whole_recordings_gives_one_labels_executions(tmp_path):
    """An action's source by config: whole recordings with an annotation table (here IMU
    CSVs and their label files) -> the executions of the action's label, for folds,
    references and CMA-ES; another format's key left at its default is no error, set it
    is."""
    from wooedtw.data.recording import load
    from wooedtw.study.sources import make_dataset

    write_recordings(tmp_path)
    source = {"name": "curl", "source": "imu-table", "path": str(tmp_path / "recordings"),
              "annotations": str(tmp_path / "labels"), "frame_rate": 24, "movement": "m01",
              "options": {"acc_unit": "counts", "acc_factor": 0.00059855,
                          "gyr_unit": "counts", "gyr_factor": 0.00013323}}
    ds = make_dataset(source, tmp_path / "curl")
    assert ds.action == "curl" and len(ds) == 20 and set(ds.subjects) == {"p1", "p2"}
    assert len(load(tmp_path / "curl")) == 20
    with pytest.raises(ValueError, match=r"actions.curl.movement: not an option of format "
                                         "imu-table"):
        make_dataset({**source, "movement": "m03"}, tmp_path / "x")
    with pytest.raises(ValueError, match=r"actions.curl.label: 'squat' is not a label"):
        make_dataset({**source, "label": "squat"}, tmp_path / "x")


def test_templates_from_chooses_executions_weights_and_onset_factors(tmp_path, capsys):
    """--use first:2 and named ids, --weights cma (CMA-ES on the other executions) and
    uniform, --sessions (each action's onset factor chosen there), --set (saved)."""
    from wooedtw.live.templates_file import TemplateSet

    write_recordings(tmp_path, subjects=("p1",))
    w = tmp_path
    assert cli(["ingest", "--format", "imu-table", str(w / "recordings"), str(w / "in"),
                "--annotations", str(w / "labels"), *IMU]) == 0
    ids = pd.read_csv(w / "in" / "executions.csv")
    first_curls = ids[(ids.label == "curl") & ids.execution.str.startswith("p1_s1")]
    assert cli(["templates-from", str(w / "in"), str(w / "two.json"), "--recordings",
                "p1_s1", "--use", "first:2"]) == 0
    ts = TemplateSet.load(w / "two.json")
    assert len(ts.templates) == 6 and [t.reference_id for t in ts.templates
                                       if t.action == "curl"] == first_curls.execution[
        :2].tolist()
    assert cli(["templates-from", str(w / "in" / "executions" / "curl"), str(w / "c.json"),
                "--use", first_curls.execution.iloc[3], "--weights", "cma",
                "--iterations", "3", "--set", "classifier=off"]) == 0
    ts = TemplateSet.load(w / "c.json")
    assert [t.reference_id for t in ts.templates] == [first_curls.execution.iloc[3]]
    assert ts.monitor_config.classifier == "off" and ts.templates[0].detector_weights is None
    assert cli(["templates-from", str(w / "in"), str(w / "u.json"), "--recordings", "p1_s1",
                "--weights", "uniform", "--sessions", str(w / "in" / "sessions" / "p1_s2"),
                "--onset-grid", "0.3", "0.5"]) == 0
    ts = TemplateSet.load(w / "u.json")
    assert ts.onset_grid == (0.3, 0.5) and all(t.onset_factor in (0.3, 0.5)
                                               for t in ts.templates)
    assert all((t.weights == 1).all() for t in ts.templates)
    assert "onset factors on 1 sessions" in capsys.readouterr().err
