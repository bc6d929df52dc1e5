"""The live layer: subsequence DTW against a plain definition, sessions and their truth,
templates on disk, the monitor on a stream, and `wooedtw monitor` in a pipe."""

import json
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import random_rotations

import wooedtw
from wooedtw.cli import main as cli
from wooedtw.data import synth
from wooedtw.data.recording import save
from wooedtw.data.rotations import euler_to_wxyz
from wooedtw.fitting import live_metrics as metrics
from wooedtw.live import (
    Monitor,
    MonitorConfig,
    SessionConfig,
    _kernels,
    load_templates,
    make_session,
    make_template,
    save_templates,
)
from wooedtw.live.classify import ActionClassifier
from wooedtw.live.template import relative

ROOT = Path(__file__).resolve().parents[1]


def test_relative_frame_matches_numpy(rng):
    rest, f = random_rotations(rng, 1, 7)[0], random_rotations(rng, 1, 7)[0]
    out = np.empty((7, 4))
    seen = np.ones(7, dtype=np.bool_)
    assert _kernels.relative_frame(rest * [1, -1, -1, -1], f * 3.0, out, seen) == 0
    np.testing.assert_allclose(out, relative(rest, f), atol=1e-12)  # unnormalised input
    held = out.copy()
    g = random_rotations(rng, 1, 7)[0]
    g[2] = np.nan
    g[5] = 0.0
    assert _kernels.relative_frame(rest * [1, -1, -1, -1], g, out, seen) == 2
    assert list(np.flatnonzero(~seen)) == [2, 5]
    np.testing.assert_array_equal(out[[2, 5]], held[[2, 5]])  # held at the last good value
    np.testing.assert_allclose(out[[0, 1, 3, 4, 6]], relative(rest, g)[[0, 1, 3, 4, 6]],
                               atol=1e-12)


@pytest.fixture(scope="module")
def squats():
    ds = synth.generate(synth.SquatConfig(n_subjects=6, n_recordings=18, seed=3))
    return ds.renamed("squat")


@pytest.fixture(scope="module")
def squat_template(squats):
    train = [r.id for r in squats if r.subject != squats.subjects[0]]
    return make_template(squats, train[0], np.ones(len(squats.joint_names)), train[1:6])


def test_session_truth_and_determinism(squats):
    cfg = SessionConfig(seed=4, sets_per_action=2, reps_per_set=(2, 3))
    s = make_session({"squat": squats}, squats.subjects[0], cfg)
    again = make_session({"squat": squats}, squats.subjects[0], cfg)
    np.testing.assert_array_equal(s.frames, again.frames)
    iv = s.intervals()
    assert 4 <= len(iv) <= 6 and (iv["first"].diff().dropna() > 0).all()
    for row in iv.itertuples():  # a repetition's frames are its recording's, unchanged
        r = squats[row.recording]
        np.testing.assert_allclose(s.frames[row.first:row.last + 1], r.rotations, atol=1e-12)
        np.testing.assert_array_equal(s.segment[row.first:row.last + 1], r.segments)
    idle = s.action < 0
    assert set(s.idle_kind[idle]) == {"still", "restless", "transition"}
    assert set(s.idle_kind[~idle]) == {""}
    np.testing.assert_allclose(np.linalg.norm(s.frames, axis=-1), 1, atol=1e-9)
    # no jumps: consecutive frames stay close everywhere, joins included
    step = np.abs(np.einsum("tkc,tkc->tk", s.frames[1:], s.frames[:-1]))
    assert step.min() > 0.97
    with pytest.raises(ValueError, match="subject 'nobody': no recordings"):
        make_session({"squat": squats}, "nobody", cfg)


def test_monitor_finds_each_repetition_once(squats, squat_template):
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    mon = Monitor([squat_template])
    action, segment, events, _ = metrics.run(mon, s)
    row = metrics.score(s, action, segment, events)
    assert row["recall"] >= 0.8 and row["precision"] >= 0.8, row
    firsts = [e.first for e in events]
    assert firsts == sorted(firsts)
    assert all(a.last < b.first for a, b in zip(events, events[1:], strict=False))
    for e in events:
        assert e.action == "squat" and e.cost_ratio > 0 and set(e.segment_frames) == set(
            squats.segment_names)


def test_final_labels_are_the_events_alignments(squats, squat_template):
    """Once a repetition has ended, each of its frames has one reference frame, in order;
    the session's final labels are idle outside the events and the template's segments of
    those frames inside; the ceiling's final labels follow each true repetition in order."""
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    _, _, events, _ = metrics.run(Monitor([squat_template]), s)
    seg = np.asarray(squat_template.segments)
    inside = np.zeros(s.n_frames, dtype=bool)
    action, segment = metrics.final_labels([squat_template], s, events)
    for e in events:
        ref = np.asarray(e.reference_frames)
        assert len(ref) == e.last - e.first + 1 and (np.diff(ref) >= 0).all()
        assert 0 <= ref.min() and ref.max() < squat_template.n_frames
        for k, name in enumerate(squat_template.segment_names):  # a frame's last cell
            assert np.sum(seg[ref] == k) <= e.segment_frames[name]["input"]
        np.testing.assert_array_equal(segment[e.first:e.last + 1], seg[ref])
        inside[e.first:e.last + 1] = True
    assert (action[inside] == 0).all() and (action[~inside] < 0).all()
    assert (segment[~inside] < 0).all()
    ca, cs = metrics.ceiling([squat_template], s, final=True)
    np.testing.assert_array_equal(ca, metrics.ceiling([squat_template], s)[0])
    for r in s.intervals().itertuples():
        part = cs[r.first:r.last + 1]
        assert (np.diff(part) >= 0).all() and part[0] == seg[0]


def test_a_start_after_long_stillness_is_where_the_movement_began(squats, squat_template):
    """Over standing still the template's rest frames cost next to nothing, so SPRING's
    own start is arbitrary there; the event's first frame must still be about one
    lead-in before the movement (here after 12 s of stillness)."""
    r = squats.recordings[1]
    seg = np.asarray(r.segments)
    lead = int(np.sum(seg == seg[0]))
    stream = np.concatenate([np.repeat(r.rotations[:1], 1500, axis=0), r.rotations,
                             np.repeat(r.rotations[-1:], 300, axis=0)])
    mon = Monitor([squat_template])
    for f in stream:
        mon.push(f)
    assert len(mon.events) == 1
    ev = mon.events[0]
    onset = 1500 + lead  # the recording's first frame of movement
    assert abs(ev.first - 1500) <= 0.5 * lead + 10, (ev.first, onset)
    assert ev.detected > onset and ev.last >= 1500 + len(seg) - lead


def test_a_templates_own_threshold_overrides_the_configs(squats, squat_template):
    """`Template.onset_factor` decides detection for that template: one far too strict
    finds nothing where the config's default finds the repetitions, and set to the
    default it changes nothing."""
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    found = metrics.run(Monitor([squat_template]), s)[2]
    same = metrics.run(Monitor([replace(squat_template, onset_factor=0.5)]), s)[2]
    strict = metrics.run(Monitor([replace(squat_template, onset_factor=1e-3)]), s)[2]
    assert len(found) >= 3 and [e.first for e in same] == [e.first for e in found]
    assert not strict
    with pytest.raises(ValueError, match="onset_factor must be > 0"):
        replace(squat_template, onset_factor=0.0)


def test_thresholds_are_chosen_one_template_at_a_time():
    """`choose_factors` finds each template's best value of a separable key with
    1 + n (grid - 1) evaluations, and keeps the start on a tie."""
    from wooedtw.fitting.onsets import choose_factors

    target, calls = (0.4, 0.6, 0.5), []

    def key(f):
        calls.append(f)
        return (-sum(abs(a - b) for a, b in zip(f, target, strict=True)),)

    factors, best = choose_factors(3, (0.4, 0.5, 0.6), 0.5, key)
    assert factors == target and best == (0.0,)
    assert len(set(calls)) == len(calls) <= 1 + 3 * 2
    assert choose_factors(2, (0.4, 0.5, 0.6), 0.5, lambda f: (1.0,))[0] == (0.5, 0.5)
    # one value for all: the best of the grid's uniform choices
    uniform, best = choose_factors(3, (0.4, 0.5, 0.6), 0.5, key, per_template=False)
    assert uniform == (0.5, 0.5, 0.5) and best[0] == pytest.approx(-0.2)


def test_a_pose_held_still_is_no_repetition(squats, squat_template):
    r = squats.recordings[0]
    still = np.repeat(r.rotations[:1], 3000, axis=0)  # 25 s standing still
    # rest from the stream's start (before 0.5): a calibration second, then idle
    start = Monitor([squat_template], MonitorConfig(rest="start"))
    assert {start.push(f).state for f in still} == {"calibrating", "idle"}
    mon = Monitor([squat_template])  # rest once held still: idle from the first frame
    assert {mon.push(f).state for f in still} == {"idle"}
    assert mon.rest.found
    # going down for real, then holding the bottom for 12 s: no repetition is reported
    bottom = int(np.flatnonzero(r.segments == 2)[0]) + 5
    down = np.concatenate([r.rotations[:bottom], np.repeat(r.rotations[bottom:bottom + 1],
                                                           1500, axis=0)])
    for f in down:
        mon.push(f)
    assert not mon.events


def _stance_template() -> tuple:
    """A template whose movement starts with a quick turn to 42 degrees (two joints) and
    then rises slowly to 60 before returning: its onset frame (30 % of the way from rest)
    lies before its stall point (45 % of the way to the peak frame), so a person who turns
    quickly and then stands still there looks, for a while, like the movement begun."""
    m = 150
    angle = np.zeros(m)
    angle[20:30] = np.linspace(0, 42, 10)
    angle[30:80] = np.linspace(42, 60, 50)
    angle[80:90] = 60
    angle[90:130] = np.linspace(60, 0, 40)
    euler = np.zeros((m, 3, 3))
    euler[:, 0, 0] = angle
    euler[:, 1, 0] = angle
    ref = euler_to_wxyz(euler, "xyz")
    seg = np.repeat(np.arange(5), [20, 60, 10, 40, 20])
    t = wooedtw.live.Template("stance", ref, seg, tuple("abcde"), ("j0", "j1", "j2"),
                              np.ones(3), 100.0)
    return t, ref


def test_a_turn_then_standing_still_before_the_peak_is_a_new_stance():
    """A follower that halts before the template's peak while no joint turns (`stall_s`)
    is dropped without an event and the held pose becomes the rest; without the rule
    (stall_share 0) the same stream is followed through the whole hold."""
    t, ref = _stance_template()
    stream = np.concatenate([np.repeat(ref[:1], 150, axis=0), ref[:35],
                             np.repeat(ref[34:35], 150, axis=0)])
    hold = slice(150 + 35 + 60, len(stream))  # 0.6 s into the hold, and on
    states = []
    for share in (0.45, 0.0):
        mon = Monitor([t], MonitorConfig(stall_share=share))
        assert mon.detector.first_frames[0] < mon.detector.stall_frames[0] or share == 0.0
        out = [mon.push(f) for f in stream]
        assert any(o.state == "active" for o in out[150:150 + 35 + 10])  # detected
        assert not mon.events
        states.append({o.state for o in out[hold]})
        if share:  # the held pose is the new rest: it is the identity against it
            rel = np.empty((3, 4))
            _kernels.relative_frame(mon.rest.rest_conj, ref[34], rel,
                                    np.ones(3, dtype=np.bool_))
            np.testing.assert_allclose(np.abs(rel[:, 0]), 1.0, atol=1e-9)
    assert states == [{"idle"}, {"active"}]


def test_event_cost_of_the_trimmed_path_is_the_alignments_own(squats, squat_template):
    """The event's mean cost over part of the path (after a trimmed start) is computed per
    cell; over the whole path it equals the aligner's cost / length (plain recursion)."""
    r = squats.recordings[3]
    mon = Monitor([squat_template])
    rest = np.repeat(r.rotations[:1], 400, axis=0)
    for f in np.concatenate([rest, r.rotations, rest]):
        if mon.push(f).event is not None:
            break
    assert len(mon.events) == 1 and not squat_template.path_weighting
    a = mon.follower.aligners[0].alignment()
    assert mon.follower._mean_cost(0, a.path) == pytest.approx(a.cost / a.length, rel=1e-9)


def test_missing_frames_are_counted_not_fatal(squats, squat_template):
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    frames = s.frames.copy()
    frames[400] = np.nan
    frames[900, 3] = 0.0  # a zero-length quaternion (occlusion) of one joint
    mon = Monitor([squat_template])
    out = [mon.push(f) for f in frames]
    out.append(mon.push(np.ones((2, 4))))  # wrong shape
    assert out[400].state == out[-1].state == "missing"
    assert out[900].state in ("idle", "active")
    assert out[900].missing_joints == [squat_template.joint_names[3]]
    assert out[901].missing_joints is None and "missing_joints" not in out[901].as_dict()
    assert mon.missing == 2 and mon.incomplete == 1 and out[401].state != "missing"


def test_a_spawned_monitor_shares_the_templates_and_finds_the_same(squats, squat_template):
    """`Monitor.spawn` (many streams in one process): the twin shares the read-only
    arrays, keeps its own state (a stream half through on the original changes nothing
    for it), and finds the events a monitor built anew finds, frame for frame."""
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    frames = s.frames.copy()
    frames[900, 3] = np.nan  # the held-joint path too
    original = Monitor([squat_template])
    for f in frames[: len(frames) // 2]:
        original.push(f)
    twin, fresh = original.spawn(), Monitor([squat_template])
    assert twin.detector.spring.constants()[0] is original.detector.spring.constants()[0]
    assert twin.follower.aligners[0].constants()[0] is original.follower.aligners[0].constants()[0]
    assert twin.buffers.relative is not original.buffers.relative
    got = [twin.push(f) for f in frames]
    want = [fresh.push(f) for f in frames]
    assert [r.as_dict() for r in got] == [r.as_dict() for r in want]
    assert [e.as_dict() for e in twin.events] == [e.as_dict() for e in fresh.events]
    assert len(twin.events) >= 4


def test_a_kernel_bound_before_its_first_call_binds_the_copy_of_its_owner():
    """A deep copy of an owner whose kernel has not run yet calls the kernel with its own
    arguments and binds its own attribute, not the original's."""
    import copy

    from numba import njit

    from wooedtw.dtw.online import bind_kernel

    @njit
    def double(x):
        return 2 * x

    class Owner:
        pass

    owner = Owner()
    bind_kernel(owner, "kernel", double)
    twin = copy.deepcopy(owner)
    assert twin.kernel(21) == 42
    assert type(twin.kernel) is not type(owner.kernel)  # the twin's is the entry point
    assert owner.kernel(2) == 4


def test_a_joint_lost_for_the_whole_stream_leaves_the_cost(squats, squat_template):
    """A marker lost from the first frame (NaN throughout): the monitor still calibrates
    and finds the same repetitions, the joint held and out of the detector's cost."""
    s = make_session({"squat": squats}, squats.subjects[1], SessionConfig(seed=4))
    mon = Monitor([squat_template])
    k = int(np.argmax(mon.detector.weights[0]))  # the joint the detector leans on most
    lost = np.zeros((s.n_frames, len(squat_template.joint_names)), dtype=bool)
    lost[:, k] = True
    full = metrics.match(s, metrics.run(mon, s)[2])[0]
    _, _, events, _ = metrics.run(mon, replace(s, missing=lost))
    without = metrics.match(s, events)[0]
    assert mon.incomplete == s.n_frames - mon.missing and len(full) >= 3
    assert len(without) >= len(full) - 1 and len(events) <= len(without) + 1


def test_templates_file_roundtrip_and_errors(tmp_path, squats, squat_template):
    other = squats.subset([r.id for r in squats.recordings[:8]]).renamed("other")
    t2 = replace(make_template(other, other.recordings[1].id, np.ones(19), [], mirror=True),
                 onset_factor=0.45)
    clf = ActionClassifier.fit({"squat": [r.rotations for r in squats.recordings[8:]],
                                "other": [r.rotations for r in other]})
    path = save_templates([squat_template, t2], tmp_path / "t.json", clf)
    back, clf2 = load_templates(path)
    assert [t.action for t in back] == ["squat", "other"] and back[1].mirror
    assert back[0].onset_factor is None and back[1].onset_factor == 0.45
    np.testing.assert_array_equal(back[0].reference, squat_template.reference)
    np.testing.assert_array_equal(back[0].rest, squat_template.rest)
    for r in squats.recordings[:6]:  # both models, the one for detection too
        for early in (False, True):
            assert clf2.predict(r.rotations[:60], early) == clf.predict(r.rotations[:60], early)
    assert clf2.early is not None and clf2.early.early is None
    np.testing.assert_array_equal(clf2.early.coef, clf.early.coef)
    doc = json.loads(path.read_text())
    doc["version"] = 99
    (tmp_path / "v.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="templates format version 99, this reads versions 1, 2"):
        load_templates(tmp_path / "v.json")
    (tmp_path / "x.json").write_text("{}")
    with pytest.raises(ValueError, match="not a wooedtw templates file"):
        load_templates(tmp_path / "x.json")


def test_template_set_keeps_the_monitor_settings_and_reads_version_1(tmp_path, squat_template):
    """The settings the onset factors were chosen under travel in the file, and the monitor
    built from it runs with them (an override by name on top); a version 1 file (no
    settings) loads with the defaults."""
    from wooedtw.live import TemplateSet

    cfg = MonitorConfig(detector="weighted", settle_s=0.4)
    ts = TemplateSet((replace(squat_template, onset_factor=0.6),), monitor_config=cfg,
                     onset_grid=(0.4, 0.5, 0.6), made_from={"fold": 1})
    back = TemplateSet.load(ts.save(tmp_path / "t.json"))
    assert back.monitor_config == cfg and back.onset_grid == (0.4, 0.5, 0.6)
    assert back.made_from == {"fold": 1} and back.templates[0].onset_factor == 0.6
    mon = back.monitor({"settle_s": 0.3})
    assert mon.config.detector == "weighted" and mon.config.settle_s == 0.3
    with pytest.raises(ValueError, match=r"--set\.settle_s: expected a number"):
        back.monitor({"settle_s": "abc"}, "--set")
    doc = json.loads((tmp_path / "t.json").read_text())
    for key in ("monitor", "onset_grid", "made_from"):
        doc.pop(key)
    doc["version"] = 1
    (tmp_path / "v1.json").write_text(json.dumps(doc))
    old = TemplateSet.load(tmp_path / "v1.json")
    assert old.monitor_config == MonitorConfig() and old.onset_grid is None


@pytest.fixture(scope="module")
def stream_files(tmp_path_factory, squats, squat_template):
    work = tmp_path_factory.mktemp("stream")
    save_templates([squat_template], work / "t.json")
    save(squats, work / "ds")
    assert cli(["sessions", str(work / "ds"), str(work / "s"), "--subject",
                squats.subjects[0], "--set", "seed=2"]) == 0
    return work


def test_monitor_in_a_pipe_answers_while_input_arrives(stream_files):
    """A subprocess fed through a pipe: its events come back before the input ends."""
    lines = (stream_files / "s" / "frames.csv").read_text().splitlines()
    reps = pd.read_csv(stream_files / "s" / "repetitions.csv")
    first_end = int(reps["last"].iloc[0])
    proc = subprocess.Popen([sys.executable, "-m", "wooedtw", "monitor",
                             str(stream_files / "t.json")], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            bufsize=1)
    upto = first_end + 200  # the first repetition and a little idle after it

    def feed():  # a capture program writing frames as they come (from its own thread)
        for line in lines[:upto]:
            proc.stdin.write(line + "\n")
            proc.stdin.flush()

    writer = threading.Thread(target=feed, daemon=True)
    try:
        writer.start()
        event, seen, deadline = None, 0, time.monotonic() + 120
        while event is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            assert line, f"the monitor stopped: {proc.stderr.read()[-1500:]}"
            out = json.loads(line)
            seen += 1
            if out.get("event") == "repetition":
                event = out
        assert event is not None and seen <= upto + 1
        assert event["action"] == "squat" and event["last"] < upto
        writer.join(timeout=60)
        assert proc.poll() is None  # still running: the input has not ended
        proc.stdin.write("not,a,frame\n")
        proc.stdin.close()
        rest = [json.loads(x) for x in proc.stdout.read().splitlines()]
        assert rest[-1]["state"] == "missing"
        assert rest[-1]["error"] == (f"line {upto + 1}: 'not' is not a number "
                                      "(comma-separated numbers)")
        assert proc.wait(timeout=60) == 0
    finally:
        proc.kill()


def test_monitor_cli_strict_and_bad_templates(stream_files, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    good = (stream_files / "s" / "frames.csv").read_text().splitlines()[:3]
    bad.write_text("\n".join(good + ["1,2,3"]) + "\n")
    capsys.readouterr()
    assert cli(["monitor", str(stream_files / "t.json"), str(bad), "--strict"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {bad}: line 4: 3 values, expected 76 (19 joints x 4)"]
    (tmp_path / "t.json").write_text(json.dumps({"format": "wooedtw-templates",
                                                 "version": 3}))
    assert cli(["monitor", str(tmp_path / "t.json"), str(bad)]) == 2
    assert "version 3" in capsys.readouterr().err


def test_classifier_tells_actions_apart(squats, rng):
    """Two made-up actions: the squats and the same squats with the arms turned by 40 deg
    throughout; the classifier sees what the rest-relative detector cannot."""
    from scipy.spatial.transform import Rotation

    from wooedtw.data.rotations import from_wxyz, to_wxyz

    arms = [k for k, j in enumerate(squats.joint_names) if "arm" in j or "hand" in j]
    turn = Rotation.from_euler("x", 40, degrees=True)

    def raised(q):
        q = q.copy()
        for k in arms:
            q[:, k] = to_wxyz(from_wxyz(q[:, k]) * turn)
        return q

    reps = [r.rotations for r in squats]
    clf = ActionClassifier.fit({"down": reps[:12], "up": [raised(q) for q in reps[:12]]})
    assert [clf.predict(q) for q in reps[12:]] == ["down"] * 6
    assert [clf.predict(raised(q)) for q in reps[12:]] == ["up"] * 6

    def right(early, share):  # of the 12 held-out first windows, how many are named right
        return sum(clf.predict(q[: len(q) // share], early=early) == "down" for q in
                   reps[12:]) + sum(clf.predict(raised(q)[: len(q) // share], early=early)
                                    == "up" for q in reps[12:])

    # the model for detection beats the main one on a repetition's first quarter and
    # fifth (mostly its rest), the window the monitor has when it detects
    assert right(True, 4) >= 11 and right(True, 4) > right(False, 4)
    assert right(True, 5) > right(False, 5)


def test_classifier_files_before_the_peak_pose_still_load(squats):
    """A classifier written before the peak-pose features (no ``features`` key) reads
    as version 1 and predicts with the K * 5 features it was fit on."""
    from wooedtw.live import classify

    reps = [r.rotations for r in squats]
    new = ActionClassifier.fit({"a": reps[:9], "b": [q[::-1] for q in reps[:9]]})
    assert new.coef.shape[1] == 9 * len(squats.joint_names)
    old = new.as_dict()
    del old["features"], old["early"]  # nor a model for detection
    k = len(squats.joint_names)
    old.update(mean=old["mean"][: 5 * k], scale=old["scale"][: 5 * k],
               coef=[row[: 5 * k] for row in old["coef"]])
    clf = ActionClassifier.from_dict(old)
    assert clf.version == 1 and classify.features(reps[0], 1).shape == (5 * k,)
    assert set(clf.probabilities(reps[0])) == {"a", "b"}
    assert clf.early is None and clf.predict(reps[0], early=True) == clf.predict(reps[0])
    with pytest.raises(ValueError, match="features version 3"):
        ActionClassifier.from_dict({**new.as_dict(), "features": 3})


def test_a_turning_template_follows_on_pose_and_turning(tmp_path, squats, squat_template):
    from dataclasses import replace

    from wooedtw.data.features import turning

    k = len(squats.joint_names)
    w2 = np.concatenate([np.ones(k), 0.5 * np.ones(k)])
    tt = replace(squat_template, turning=(0.1, 4.0), turning_weights=w2, mirror=True)
    # the follower's reference is the rest-relative pose with its turning appended;
    # the mirrored variant mirrors the turning weights with the joints
    (ref, w), (mref, mw) = tt.follower_variants()
    rel = tt.variants()[0][1]
    lag = round(0.1 * squats.recordings[0].frame_rate)
    np.testing.assert_array_equal(ref, np.concatenate([rel, turning(rel, lag, 4.0)], axis=1))
    np.testing.assert_array_equal(w, w2)
    assert mref.shape == ref.shape and mw.shape == (2 * k,)
    # a session is followed on both halves and its repetitions found once each
    s = make_session({"squat": squats}, squats.subjects[0], SessionConfig(seed=2))
    mon = Monitor([replace(tt, mirror=False)])
    assert mon.follower.aligners[0].n_joints == 2 * k
    action, segment, events, _ = metrics.run(mon, s)
    row = metrics.score(s, action, segment, events)
    assert row["recall"] >= 0.8 and row["precision"] >= 0.8, row
    # the templates file keeps turning and its weights; old files (without) still load
    back, _ = load_templates(save_templates([tt], tmp_path / "t.json"))
    assert back[0].turning == (0.1, 4.0)
    np.testing.assert_array_equal(back[0].turning_weights, w2)
    with pytest.raises(ValueError, match="turning_weights must have 2 x 19"):
        replace(tt, turning_weights=np.ones(k))
    with pytest.raises(ValueError, match="turning and turning_weights go together"):
        replace(squat_template, turning=(0.1, 4.0))
