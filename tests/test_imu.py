"""Inertial units and real continuous sessions: vector channels, IMU readers, annotated
recordings, the monitor on back-to-back repetitions, the anchor's figures."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wooedtw
from wooedtw.data.annotations import Annotations, read_annotations
from wooedtw.data.channels import Channel, lift, unlift, vector_cost
from wooedtw.data.cutting import executions, session_of
from wooedtw.data.imu import ImuRecording, ImuRepresentation, OrientationFilter
from wooedtw.data.readers.imu_table import read_imu_table
from wooedtw.data.readers.physio_imu import PhysioSession, read_physio_unit
from wooedtw.live import Monitor, MonitorConfig, Template
from wooedtw.study import physio_sessions

PHYSIO = Path(__file__).resolve().parents[2] / "shared" / "data" / "physio-imu"


@settings(max_examples=60, deadline=None)
@given(x=st.lists(st.floats(-15, 15), min_size=3, max_size=3),
       y=st.lists(st.floats(-15, 15), min_size=3, max_size=3))
def test_vector_cost_is_zero_for_equal_bounded_and_symmetric(x, y):
    x, y = np.array(x), np.array(y)
    assert vector_cost(x, x, 20.0) == pytest.approx(0.0, abs=1e-12)
    c = vector_cost(x, y, 20.0)
    assert -1e-12 <= c <= 1.0 + 1e-12  # 1 - |dot| of unit vectors, up to rounding
    assert c == pytest.approx(vector_cost(y, x, 20.0), abs=1e-12)
    if np.linalg.norm(x) <= 20.0:  # clipped beyond its scale, given back within it
        np.testing.assert_allclose(unlift(lift(x, 20.0), 20.0), x, atol=1e-9)
    else:
        assert np.linalg.norm(unlift(lift(x, 20.0), 20.0)) == pytest.approx(20.0)


def test_vector_cost_grows_with_distance_and_opposites_stay_apart():
    base = np.array([0.0, 0.0, 9.81])
    costs = [vector_cost(base, base + [d, 0, 0], 19.62) for d in (0.5, 2, 5, 10)]
    assert all(a < b for a, b in zip(costs, costs[1:], strict=False))
    # x and -x do not fold onto each other (the clip keeps 1 + x.y/s^2 >= 0)
    assert vector_cost(base, -base, 19.62) > vector_cost(base, base + [5, 0, 0], 19.62)


def test_kernels_compare_lifted_vectors_with_the_vector_cost(rng):
    q = rng.normal(0, 5, (12, 2, 3))
    r = rng.normal(0, 5, (9, 2, 3))
    w = np.array([0.7, 1.3])
    m = wooedtw.local_cost(lift(q, 19.62), lift(r, 19.62), w)
    expect = sum(w[k] * vector_cost(q[:, None, k], r[None, :, k], 19.62) for k in range(2))
    np.testing.assert_allclose(m, expect, atol=1e-12)


def test_imu_stream_equals_the_offline_channels(rng):
    raw = ImuRecording(rng.normal(0, 1, (80, 2, 9)) + [0, 0, 9.8, 0, 0, 0, 0.5, 0, 0.2],
                       ("a", "b"), 25.0)
    for rep in (ImuRepresentation(channels=("acc", "gyr", "mag"), lowpass_hz=3.0),
                ImuRepresentation(channels=("orientation", "gyr"))):
        offline = rep.frames(raw)
        s = rep.stream(raw.units, raw.frame_rate)
        online = np.stack([s.push(x) for x in raw.samples])
        np.testing.assert_allclose(offline, online, atol=1e-12)
        assert offline.shape[1] == len(rep.channel_list(raw.units))
        np.testing.assert_allclose(np.linalg.norm(offline, axis=-1), 1.0, atol=1e-9)


def test_orientation_filter_follows_a_turn_about_gravity():
    rate = 100.0
    gyr = np.tile([0.0, 0.0, np.radians(45.0)], (200, 1))  # 45 deg/s about z for 2 s
    acc = np.tile([0.0, 0.0, 9.81], (200, 1))
    f = OrientationFilter(rate, "madgwick", use_mag=False)
    q = f.run(np.concatenate([acc, gyr, np.full((200, 3), np.nan)], axis=1))
    angle = np.degrees(2 * np.arccos(np.clip(abs(q[-1] @ q[0]), 0, 1)))
    assert angle == pytest.approx(90.0, abs=3.0)


def _table(tmp_path, n=50, rate=50.0, mag=True):
    t = np.arange(n) / rate
    cols = {"time": t}
    for u in ("wrist", "thigh"):
        for trip in ("acc", "gyr") + (("mag",) if mag else ()):
            for a in "xyz":
                cols[f"{u}_{trip}_{a}"] = np.sin(t + len(u)) + (9.8 if (trip, a) == ("acc", "z")
                                                                else 0.0)
    path = tmp_path / "imu.csv"
    pd.DataFrame(cols).to_csv(path, index=False)
    return path


def test_imu_table_reads_units_and_rate_and_a_missing_magnetometer(tmp_path):
    rec = read_imu_table(_table(tmp_path, mag=False))
    assert rec.units == ("wrist", "thigh") and rec.frame_rate == pytest.approx(50.0)
    assert np.isnan(rec.samples[:, :, 6:9]).all() and np.isfinite(rec.samples[:, :, :6]).all()
    frames = ImuRepresentation(channels=("acc", "gyr", "mag")).frames(rec)
    assert np.isnan(frames[:, 2::3]).all()  # the mag channels: missing, not made up


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d.drop(columns=["wrist_gyr_y"]), "no column wrist_gyr_y"),
    (lambda d: d.assign(extra=1), "column 'extra' is neither"),
    (lambda d: d.assign(time=d.time[::-1].to_numpy()), "must increase"),
    (lambda d: d.assign(wrist_acc_x=["a"] * len(d)), "not a number"),
    (lambda d: d.drop(columns=["thigh_mag_z"]), "2 of the 3 mag columns"),
])
def test_bad_imu_tables_are_refused_by_name(tmp_path, edit, message):
    path = _table(tmp_path)
    edit(pd.read_csv(path)).to_csv(path, index=False)
    with pytest.raises(ValueError, match=message):
        read_imu_table(path)


def test_physio_unit_file_errors_name_the_line(tmp_path):
    path = tmp_path / "test.txt"
    head = "time index;acc_x;acc_y;acc_z;gyr_x;gyr_y;gyr_z;mag_x;mag_y;mag_z\n"
    path.write_text(head + "1;1;2;3;4;5;6;7;8;9\n2;1;2;3\n")
    with pytest.raises(ValueError, match="line 3 has 4 values, expected 10"):
        read_physio_unit(path)
    path.write_text(head + "1;1;2;3;4;5;6;7;8;9\n3;1;2;3;4;5;6;7;8;9\n")
    with pytest.raises(ValueError, match="line 3 has time index 3, expected 2"):
        read_physio_unit(path)


def test_annotations_trim_a_small_overlap_and_refuse_a_large_one(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("start,end,type\n10,50,0\n48,90,1\n")
    a = read_annotations(path, 100, "x", ("correct", "too fast"))
    assert a.last.tolist() == [47, 89] and a.kind == ("correct", "too fast")
    path.write_text("start,end,type\n10,50,0\n30,90,1\n")
    with pytest.raises(ValueError, match="overlap by 20 frames"):
        read_annotations(path, 100, "x", ("correct", "too fast"))
    path.write_text("start,end\n10,200\n")
    with pytest.raises(ValueError, match="past the recording's 100"):
        read_annotations(path, 100, "x")


def bump_session(n_reps=3, gap=0, rate=25.0, rng=None):
    """Channels of back-to-back bumps of one vector channel (a limb raised and lowered),
    with rest before and after, and their annotations."""
    rng = rng or np.random.default_rng(0)
    m = 60
    t = np.linspace(0, np.pi, m)
    one = np.zeros((m, 2, 3))
    one[:, 0, 0] = 8 * np.sin(t) ** 2
    one[:, 1, 2] = 1.5 * np.sin(2 * t)
    rest = np.zeros((40, 2, 3))
    parts, first, last, pos = [rest], [], [], 40
    for _ in range(n_reps):
        parts.append(one + rng.normal(0, 0.05, one.shape))
        first.append(pos)
        last.append(pos + m - 1)
        pos += m
        if gap:
            parts.append(np.zeros((gap, 2, 3)))
            pos += gap
    parts.append(rest)
    x = np.concatenate(parts) + [0, 0, 9.8]
    frames = lift(x, 19.62)
    notes = Annotations(np.array(first), np.array(last), ("raise",) * n_reps,
                        ("correct",) * n_reps)
    seg = np.minimum(np.arange(m) * 5 // m, 4)
    template = Template("raise", lift(one + [0, 0, 9.8], 19.62), seg, tuple("abcde"),
                        ("acc", "gyr"), np.ones(2), rate, rest_relative=False,
                        channels=(Channel("acc", "vector", 19.62), Channel("gyr", "vector", 19.62)),
                        execution="correct")
    return frames, notes, template


def aligned_executions(frames, notes, template, subject, prefix):
    """The annotated executions of a bump session, their segments from the alignment to
    the session's template (no signal marks them)."""
    ref = wooedtw.data.recording.Recording("ref", template.reference, template.segments,
                                            subject, 25.0)
    return executions(frames, notes, 25.0, subject, prefix,
                      reference=lambda label, kind: ref)


def physio_session(frames, notes, template, subject, action):
    """A bump session as the physio-imu reader gives one: a subject's session of one
    action with its executions' truth."""
    reps = aligned_executions(frames, notes, template, subject, f"{subject}_{action}")
    return PhysioSession(subject, action, session_of(frames, notes, reps, 25.0, subject,
                                                     [action]))


def test_monitor_without_rest_splits_back_to_back_repetitions():
    frames, notes, template = bump_session(n_reps=4)
    mon = Monitor([template])
    out = [mon.push(f) for f in frames]
    assert "calibrating" not in {o.state for o in out}  # compared as they come
    got = [(e.first, e.last) for e in mon.events]
    assert len(got) == 4, got
    for (a, b), (ta, tb) in zip(got, zip(notes.first, notes.last, strict=True), strict=True):
        assert physio_sessions.interval_iou(a, b, ta, tb) >= 0.7


def test_the_repetition_in_progress_is_reported_when_the_stream_ends():
    frames, notes, template = bump_session(n_reps=1)
    mon = Monitor([template])
    for f in frames[: notes.first[0] + 40]:  # stops two thirds through
        mon.push(f)
    ev = mon.finish()
    assert ev is not None and not ev.complete and ev.last == notes.first[0] + 39
    assert mon.follower.active is None and mon.finish() is None


def test_annotated_executions_and_session_truth():
    frames, notes, template = bump_session(n_reps=3, gap=20)
    reps = aligned_executions(frames, notes, template, "s1", "s1_raise")
    assert [r.n_frames for r in reps] == [60, 60, 60]
    assert all(r.source.endswith("segments: alignment") for r in reps)
    sess = session_of(frames, notes, reps, 25.0, "s1", ["raise"])
    assert sess.intervals()[["first", "last"]].values.tolist() == [
        [int(a), int(b)] for a, b in zip(notes.first, notes.last, strict=True)]
    assert len(sess.idle_intervals()) == 4 and sess.executions == ("correct",) * 3


def test_the_anchors_figures_count_as_defined():
    truth = pd.DataFrame({"repetition": [0, 1], "action": ["raise", "raise"],
                          "first": [10, 80], "last": [69, 139], "execution": ["correct"] * 2})

    class E:
        def __init__(self, a, b, act="raise", ex="correct"):
            self.first, self.last, self.detected, self.reported = a, b, a + 5, b + 2
            self.action, self.execution = act, ex

    events = [E(12, 70), E(150, 190), E(81, 135, ex="too fast")]
    res = physio_sessions.SessionResult("s1", "raise", truth, events, [(0, 9), (140, 200)], 25.0,
                                   10.0)
    fig = physio_sessions.figures([res])
    assert fig["matched"] == 2 and fig["missed_pct"] == 0
    assert fig["false_alarms"] == 1 and fig["false_alarms_pct_idle_intervals"] == 50.0
    # (0, 9) is 0.4 s at 25 fps: left out of the >= 1 s figures; (140, 200) is hit
    assert fig["false_alarms_pct_idle_1s"] == fig["false_alarms_pct_idle_1s_any"] == 100.0
    graze = physio_sessions.SessionResult("s1", "raise", truth, [*events[:1], E(100, 150),
                                                             events[2]],
                                     [(0, 9), (140, 200)], 25.0, 10.0)
    fig = physio_sessions.figures([graze])  # (100, 150): 11 of its 51 frames in (140, 200)
    assert fig["false_alarms_pct_idle_1s"] == 0.0
    assert fig["false_alarms_pct_idle_1s_any"] == 100.0
    assert fig["exercise_type_accuracy_pct"] == 50.0 and fig["f1"] == pytest.approx(0.8)


def bump(m, size):
    """One bump of a raised limb: m frames, `size` the acceleration's peak."""
    t = np.linspace(0, np.pi, m)
    one = np.zeros((m, 2, 3))
    one[:, 0, 0] = size * np.sin(t) ** 2
    one[:, 1, 2] = 0.2 * size * np.sin(2 * t)
    return one + [0, 0, 9.8]


def test_ingest_an_imu_table_and_its_annotations_with_no_python(tmp_path, capsys):
    """`wooedtw ingest --format imu-table`: a recording of back-to-back executions (an IMU
    table with a missing magnetometer) and its annotation table become a data set of the
    executions, typed and segmented, and the session with its truth; a bad table is one
    line and exit 2."""
    from wooedtw.cli import main as cli
    from wooedtw.data.recording import load
    from wooedtw.data.sessions import load_session

    rate, m = 25.0, 60
    x = np.zeros((40 + 4 * m + 40, 2, 3)) + [0, 0, 9.8]
    t = np.linspace(0, np.pi, m)
    for k in range(4):  # four raises of the wrist, back to back
        x[40 + k * m: 40 + (k + 1) * m, 0, 0] += 8 * np.sin(t) ** 2
        x[40 + k * m: 40 + (k + 1) * m, 1, 2] += 1.5 * np.sin(2 * t)
    cols = {"time": np.arange(len(x)) / rate}
    for u, name in enumerate(("acc", "gyr")):
        for a, axis in enumerate("xyz"):
            cols[f"wrist_{name}_{axis}"] = x[:, u, a]
    pd.DataFrame(cols).to_csv(tmp_path / "rec.csv", index=False)
    pd.DataFrame({"start": [40 + k * m for k in range(4)],
                  "end": [40 + (k + 1) * m for k in range(4)],
                  "label": ["raise"] * 4, "type": [0, 0, 1, 1]}
                 ).to_csv(tmp_path / "ann.csv", index=False)
    out = tmp_path / "out"
    assert cli(["ingest", "--format", "imu-table", str(tmp_path / "rec.csv"), str(out),
                "--annotations", str(tmp_path / "ann.csv"), "--subject", "p1",
                "--representation", 'channels=["acc","gyr"]']) == 0
    ds = load(out / "executions" / "raise")  # one data set per label
    assert len(ds) == 4 and set(ds.subjects) == {"p1"} and not ds.rest_relative
    assert [len(r.rotations) for r in ds] == [m] * 4
    assert sorted({r.execution for r in ds}) == ["0", "1"]  # type codes as written
    assert [r.id for r in ds] == [f"p1_rec_{k:03d}" for k in range(4)]  # subject and file
    session = load_session(out / "sessions" / "p1_rec")
    truth = session.intervals()
    assert truth["first"].tolist() == [40 + k * m for k in range(4)]
    assert truth["last"].tolist() == [39 + (k + 1) * m for k in range(4)]
    assert "4 executions" in capsys.readouterr().out
    (tmp_path / "bad.csv").write_text("time,wrist_acc_x\n0,1\n0.04,x\n")
    assert cli(["ingest", "--format", "imu-table", str(tmp_path / "bad.csv"), str(out),
                "--annotations", str(tmp_path / "ann.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.csv" in err[0], err


def test_each_event_gets_the_execution_type_of_its_template():
    """Templates of three execution types of one action: a correct bump, one as large in
    half the frames (too fast) and one as long at half the size (low amplitude). Each
    repetition of a stream of all three is named by its type: tempo from the duration,
    amplitude from the DTW cost (`MonitorConfig.type_cost`); by duration alone the
    low-amplitude ones pass for correct."""
    rng = np.random.default_rng(3)
    kinds = {"correct": (60, 8.0), "too fast": (30, 8.0), "low amplitude": (60, 4.0)}
    ch = (Channel("acc", "vector", 19.62), Channel("gyr", "vector", 19.62))
    templates = [Template("raise", lift(bump(m, a), 19.62), np.minimum(np.arange(m) * 5 // m, 4),
                          tuple("abcde"), ("acc", "gyr"), np.ones(2), 25.0, rest_relative=False,
                          channels=ch, execution=k) for k, (m, a) in kinds.items()]
    order = ["correct", "low amplitude", "too fast", "correct", "too fast", "low amplitude"]
    parts = [np.zeros((40, 2, 3)) + [0, 0, 9.8]]
    for k in order:
        m, a = kinds[k]
        parts += [bump(m, a) + rng.normal(0, 0.05, (m, 2, 3)),
                  np.zeros((25, 2, 3)) + [0, 0, 9.8]]
    frames = lift(np.concatenate(parts), 19.62)
    named = {}
    for cost in (0.3, 0.0):
        mon = Monitor(templates, MonitorConfig(type_cost=cost))
        for f in frames:
            mon.push(f)
        mon.finish()
        named[cost] = [e.execution for e in mon.events]
    assert named[0.3] == order
    assert named[0.0].count("low amplitude") < 2


@pytest.mark.skipif(not PHYSIO.is_dir(), reason="../shared/data/physio-imu is absent")
def test_physio_imu_exercise_reads_executions_templates_and_sessions():
    from wooedtw.data.readers.physio_imu import read_exercise

    ds, tm, sessions = read_exercise(PHYSIO, 1, ImuRepresentation(channels=("acc", "gyr")),
                                     subjects=(1,))
    assert len(ds) == 30 and len(tm) == 3 and len(sessions) == 1
    assert {r.execution for r in ds} == {"correct", "too fast", "low amplitude"}
    s = sessions[0].session
    ann = pd.read_csv(PHYSIO / "annotations" / "annotations_s1_e1_annotations.csv")
    assert s.intervals()["first"].tolist() == sorted(ann.start.tolist())
    assert len(ds.channels) == 10 and not ds.rest_relative
    # the own-template monitor finds most of the session's executions, live
    mon = Monitor(physio_sessions.own_templates({"e1": tm}, "s1"), MonitorConfig())
    fig = physio_sessions.figures([physio_sessions.run_session(mon, sessions[0])])
    assert fig["matched"] >= 25 and fig["exercise_accuracy_pct"] == 100.0


@pytest.mark.skipif(not PHYSIO.is_dir(), reason="../shared/data/physio-imu is absent")
def test_physio_imu_template_session_gives_the_other_executions_of_each_type():
    """The template session holds three executions of each type, one annotated: two
    more of each type are found, the annotated ones stay as they were (where they sit
    in the session: `tests/test_other_executions.py` on generated sessions)."""
    from wooedtw.data.readers.physio_imu import is_annotated, read_exercise

    rep = ImuRepresentation(channels=("acc", "gyr", "mag"))
    _, plain, _ = read_exercise(PHYSIO, 2, rep, subjects=(1, 2))
    _, tm, _ = read_exercise(PHYSIO, 2, rep, subjects=(1, 2), found=2)
    anchors = [r for r in tm if is_annotated(r)]
    assert [r.id for r in anchors] == [r.id for r in plain]
    for s in ("s1", "s2"):
        mine = [r for r in tm if r.subject == s]
        found = [r for r in mine if not is_annotated(r)]
        assert len(found) == 6
        assert sorted(r.execution for r in found) == sorted(
            [r.execution for r in mine if is_annotated(r)] * 2)
    assert physio_sessions.has_found({"e2": tm}) and not physio_sessions.has_found({"e2": plain})


def test_leave_one_subject_out_runs_each_training_subject_once_per_factors(monkeypatch):
    """The onset factors chosen leave one subject out: each training subject's sessions run
    once per set of factors and serve every fold that trains on them (and a second protocol
    given the same memo), with the same figures as running them anew in every fold."""
    sessions, templates = [], {}
    for i, s in enumerate(("s1", "s2", "s3")):
        frames, notes, template = bump_session(n_reps=3, gap=15,
                                               rng=np.random.default_rng(10 + i))
        sessions.append(physio_session(frames, notes, template, s, "raise"))
        templates[s] = [template]
    runs = []
    run_session = physio_sessions.run_session

    def counted(monitor, ps):
        runs.append(ps.subject)
        return run_session(monitor, ps)

    monkeypatch.setattr(physio_sessions, "run_session", counted)

    def own(subject, exercise):
        return templates[subject]

    grid = (0.3, 0.5)
    plain = physio_sessions.loso(sessions, own, grid, train_templates_of=lambda held, s: own(s, ""))
    n_plain = len(runs)
    runs.clear()
    memo = {}
    fig, res, chosen = physio_sessions.loso(sessions, own, grid, memo=memo)
    assert fig == {**plain[0], "us_per_frame_median": fig["us_per_frame_median"]}
    assert chosen == plain[2]
    assert [(e.first, e.last) for r in res for e in r.events] == [
        (e.first, e.last) for r in plain[1] for e in r.events]
    # training runs: once per subject and factors (3 x 2), not once per fold (2 x 2 x 3);
    # plus each held-out subject's own run
    assert n_plain == 3 * 2 * 2 + 3 and len(runs) == 3 * 2 + 3, (n_plain, len(runs))
    runs.clear()
    physio_sessions.loso(sessions, own, grid, known=False, memo=memo)
    assert len(runs) == 3  # the second protocol trained on the same runs: only the tests


def test_onset_factors_can_weigh_the_alarms_on_exercises_without_a_template():
    """With `unknown_alarms` w, each fold's factor is the one with the best training F1
    less w times the training sessions' detections per execution when their own
    exercise's templates are left out; w = 0 is the F1 alone. Here a raise (a bump) and a
    lift (the same at a third of its size, done at 0.6 of the raise's): both factors find
    every execution, but the looser one also takes more lifts for raises."""
    from dataclasses import replace

    sessions, templates = [], {}
    for i, s in enumerate(("s1", "s2", "s3")):
        for action, size, done in (("raise", 1.0, 0.6), ("lift", 0.35, 0.35)):
            frames, notes, template = bump_session(n_reps=3, gap=15,
                                                   rng=np.random.default_rng(20 + i))
            x = unlift(frames, 19.62)
            x[..., 0] *= done
            frames = lift(x, 19.62)
            notes = replace(notes, label=(action,) * len(notes.label))
            template = replace(template, action=action,
                               reference=lift(unlift(template.reference, 19.62) * [size, 1, 1],
                                              19.62))
            sessions.append(physio_session(frames, notes, template, s, action))
            templates.setdefault(s, []).append(template)

    def own(subject, exercise):
        return [t for t in templates[subject] if t.action != exercise]

    grid = (0.6, 0.3)  # from 0.6: the F1 alone keeps it on a tie
    picked = {}
    for weight in (0.0, 1.0):
        memo = {}
        _, _, chosen = physio_sessions.loso(sessions, own, grid, memo=memo, unknown_alarms=weight)
        for held, f in chosen.items():
            score = {}
            for g in grid:
                train = [x for x in ("s1", "s2", "s3") if x != held]
                fig = physio_sessions.figures([r for x in train
                                          for r in memo[(x, "Monitor", ("correct",), (g,), "")]])
                alarms = sum(len(r.events) for x in train for r in memo.get(
                    (x, "Monitor", ("correct",), (g,), "unknown"), []))
                score[g] = (round(fig["f1"] - weight * alarms / fig["executions"], 9),
                            -fig["false_alarms"] - (alarms if weight else 0))
            assert score[f["correct"]] == max(score.values()), (weight, held, f, score)
        assert any(k[-1] == "unknown" for k in memo) == (weight > 0)
        picked[weight] = {f["correct"] for f in chosen.values()}
    assert picked == {0.0: {0.6}, 1.0: {0.3}}


def test_population_templates_leave_out_every_subject_named_and_reuse_the_costs():
    """Population templates: per execution type the medoid of the executions of every
    subject not left out; with a costs cache the same medoids, each type's DTW costs
    computed once for all subsets."""
    from wooedtw.data.channels import Channel
    from wooedtw.data.recording import Dataset

    recs = []
    for i, s in enumerate(("s1", "s2", "s3", "s4")):
        frames, notes, template = bump_session(n_reps=4, gap=10,
                                               rng=np.random.default_rng(40 + i))
        notes = Annotations(notes.first, notes.last, notes.label,
                            ("correct", "too fast") * 2)
        recs += aligned_executions(frames, notes, template, s, f"{s}_raise")
    ds = Dataset("raise", ("acc", "gyr"), tuple("abcde"), tuple(recs),
                 channels=(Channel("acc", "vector", 19.62), Channel("gyr", "vector", 19.62)),
                 rest_relative=False)
    subject = {r.id: r.subject for r in ds}
    costs = {}
    for left in ("s1", {"s1", "s2"}, {"s3", "s4"}, ()):
        plain = physio_sessions.population_templates({"raise": ds}, left)
        cached = physio_sessions.population_templates({"raise": ds}, left, costs=costs)
        assert [t.reference_id for t in plain] == [t.reference_id for t in cached]
        assert [t.execution for t in cached] == ["correct", "too fast"]
        gone = {left} if isinstance(left, str) else set(left)
        assert not {subject[t.reference_id] for t in cached} & gone
    assert sorted(costs) == [("raise", "correct"), ("raise", "too fast")]
    assert costs["raise", "correct"][1].shape == (8, 8)  # all four subjects' executions


def test_the_continuous_parts_combine_to_the_tables_of_one_job(tmp_path):
    """The workflow runs the continuous study's parts as jobs side by side (own templates,
    the same with the whole template sessions, population, SPRING); their tables,
    written and read back, combine to the published tables of the study run as one job,
    byte for byte."""
    pub = Path(__file__).resolve().parents[1] / "reports" / "physio-imu" / "continuous"
    tables = {n: pd.read_csv(pub / f"{n}.csv") for n in ("summary", "sessions", "matches",
                                                         "factors")}

    def part_of(t):
        spring = t.design.str.startswith("SPRING")
        session = t.protocol.str.endswith("(whole template session)")
        return np.where(spring, "spring", np.where(
            t.protocol == "population", "population", np.where(session, "session", "own")))

    parts = []
    for part in physio_sessions.PARTS:
        folder = tmp_path / part
        physio_sessions.write_part({n: t[part_of(t) == part].reset_index(drop=True)
                               for n, t in tables.items()}, folder)
        parts.append(physio_sessions.read_part(folder))
    physio_sessions.combine(parts, tmp_path / "out")
    for name in ("summary", "sessions", "matches", "factors", "headline"):
        assert (tmp_path / "out" / f"{name}.csv").read_bytes() == \
            (pub / f"{name}.csv").read_bytes(), name
    with pytest.raises(ValueError, match="missing"):
        physio_sessions.read_part(tmp_path / "nothing")


def test_found_templates_are_told_apart_from_the_annotated_ones():
    """The session part needs templates found in the template sessions (`has_found`);
    the other parts take the annotated ones only (`is_annotated`, by id)."""
    from wooedtw.data.channels import Channel
    from wooedtw.data.readers.physio_imu import is_annotated
    from wooedtw.data.recording import Dataset

    frames, notes, template = bump_session(n_reps=2, gap=10, rng=np.random.default_rng(7))
    recs = (aligned_executions(frames, notes, template, "s1", "s1_raise_template")
            + aligned_executions(frames, notes, template, "s1", "s1_raise_found"))
    channels = (Channel("acc", "vector", 19.62), Channel("gyr", "vector", 19.62))
    ds = Dataset("raise", ("acc", "gyr"), tuple("abcde"), tuple(recs), channels=channels,
                 rest_relative=False)
    assert [is_annotated(r) for r in ds] == [True, True, False, False]
    anchors = ds.subset([r.id for r in ds if is_annotated(r)])
    assert physio_sessions.has_found({"raise": ds})
    assert not physio_sessions.has_found({"raise": anchors})
    assert len(physio_sessions.own_templates({"raise": ds}, "s1")) == 4
