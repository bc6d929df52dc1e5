"""The repetition counter (`wooedtw.live.counter`): its kernel against a plain Python
dynamic programme, exact counts on repetitions back to back, the filler, several actions,
and the landmarks it reads (`wooedtw.data.landmarks`, the ``landmarks`` reader, stream
lines), with bad landmark files named in one line."""

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wooedtw.cli import main
from wooedtw.data.channels import lift
from wooedtw.data.landmarks import (
    MEDIAPIPE,
    LandmarkOptions,
    channel_values,
    landmark_frames,
    mirror_image,
    normalised,
)
from wooedtw.data.readers import reader
from wooedtw.data.readers.base import ReadOptions
from wooedtw.data.readers.landmarks import landmark_line
from wooedtw.live.counter import (
    NO_ACTION,
    CounterConfig,
    CountingMonitor,
    RepetitionCounter,
    cycle_template,
    motion_energy,
    movement_weights,
    period_template,
)
from wooedtw.live.stream import parse_frame

CHANNELS = LandmarkOptions().channels()
K = len(CHANNELS)


def repetition(rng, n, k=K, amp=0.2, base=None):
    """One smooth cycle of k 2-D vectors lifted (m, k, 4): out and back."""
    t = np.linspace(0, 2 * np.pi, n)[:, None, None]
    base = rng.uniform(-0.4, 0.4, (1, k, 3)) if base is None else base
    x = base + rng.normal(0, amp, (1, k, 3)) * np.sin(t) + \
        rng.normal(0, amp / 2, (1, k, 3)) * (1 - np.cos(t))
    x[..., 2] = 0.0
    return lift(x, 1.0), base


def resampled(ref, n):
    """`ref` (m, k, 4) played at another tempo: n frames."""
    src = np.linspace(0, len(ref) - 1, n)
    lo = np.floor(src).astype(int)
    hi = np.minimum(lo + 1, len(ref) - 1)
    a = (src - lo)[:, None, None]
    out = (1 - a) * ref[lo] + a * ref[hi]
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def reference_count(frames, refs, weights, groups, fill, max_skip):
    """The counter's recursion written out plainly (the module docstring of `_cycle`):
    per group (cost, count) of the best path ending in the filler or a template frame."""
    inf = float("inf")
    states = [(k, j) for k in range(len(refs)) for j in range(len(refs[k]))]
    n_groups = max(groups) + 1

    def local(f, k, j):
        seen = [c for c in range(len(f)) if np.isfinite(f[c]).all()]
        if not seen:
            return 0.0
        w = weights[k]
        c = sum(w[i] * (1 - abs(float(f[i] @ refs[k][j, i]))) for i in seen)
        return c * w.sum() / sum(w[i] for i in seen)

    d = {s: inf for s in states}
    cnt = {s: 0 for s in states}
    fd = [fill[g] for g in range(n_groups)]
    fc = [0] * n_groups
    for k in range(len(refs)):
        d[k, 0] = local(frames[0], k, 0)
    for f in frames[1:]:
        any_seen = np.isfinite(f).all(axis=1).any()
        nd, nc = {}, {}
        for k, j in states:
            cands = [(d[k, j], cnt[k, j])]
            if j == 0:
                g = groups[k]
                cands.append((fd[g], fc[g]))
                cands += [(d[k2, len(refs[k2]) - 1], cnt[k2, len(refs[k2]) - 1] + 1)
                          for k2 in range(len(refs)) if groups[k2] == g]
            else:
                cands += [(d[k, j - q], cnt[k, j - q]) for q in range(1, max_skip + 1)
                          if j - q >= 0]
            best = min(cands, key=lambda c: c[0])
            nd[k, j] = best[0] + local(f, k, j)
            nc[k, j] = best[1]
        nfd, nfc = [], []
        for g in range(n_groups):
            cands = [(fd[g], fc[g])] + [(d[k2, len(refs[k2]) - 1],
                                         cnt[k2, len(refs[k2]) - 1] + 1)
                                        for k2 in range(len(refs)) if groups[k2] == g]
            best = min(cands, key=lambda c: c[0])
            nfd.append(best[0] + (fill[g] if any_seen else 0.0))
            nfc.append(best[1])
        d, cnt, fd, fc = nd, nc, nfd, nfc
    return d, cnt, fd, fc


def test_kernel_matches_the_plain_recursion(rng):
    k = 3
    refs = [repetition(rng, n, k)[0] for n in (6, 9, 5)]
    stream = np.concatenate([resampled(refs[0], 8), resampled(refs[1], 7), refs[2],
                             resampled(refs[0], 5)])
    stream = stream + rng.normal(0, 0.01, stream.shape)
    stream /= np.linalg.norm(stream, axis=-1, keepdims=True)
    stream[4, 1] = np.nan          # a channel missing
    stream[10] = np.nan            # a frame missing
    names = tuple(f"c{i}" for i in range(k))
    from wooedtw.live.template import Template

    tm = [Template(a, r, np.zeros(len(r), dtype=int), ("rep",), names, np.ones(k), 30.0,
                   rest_relative=False) for r, a in zip(refs, "xyx", strict=True)]
    cfg = CounterConfig(filler=2.0, max_tempo=2, weights="movement")
    counter = RepetitionCounter(tm, cfg)
    for f in stream:
        counter.push(f)
    weights = [movement_weights(r) for r in refs]
    energy = [motion_energy(r, w) for r, w in zip(refs, weights, strict=True)]
    fill = [2.0 * np.median([energy[0], energy[2]]), 2.0 * energy[1]]
    d, cnt, fd, fc = reference_count(stream, refs, weights, [0, 1, 0], fill, 2)
    flat = [d[k, j] for k in range(3) for j in range(len(refs[k]))]
    np.testing.assert_allclose(counter.d, flat, rtol=1e-9)
    assert list(counter.cnt) == [cnt[k, j] for k in range(3) for j in range(len(refs[k]))]
    np.testing.assert_allclose(counter.fd, fd, rtol=1e-9)
    assert list(counter.fcnt) == fc


@pytest.mark.parametrize("lead", ["walk", "still"])
@pytest.mark.parametrize("n_reps", [1, 4, 9])
def test_repetitions_back_to_back_are_counted_exactly(rng, n_reps, lead):
    ref, base = repetition(rng, 60)
    tempi = rng.uniform(0.7, 1.5, n_reps)
    parts = [resampled(ref, int(60 * s)) for s in tempi]
    truth, t = [], 0
    for p in parts:
        truth.append((t, t + len(p) - 1))
        t += len(p)
    # before and after: someone walking into view and away, in no pose of the movement,
    # or standing still in the movement's first pose (not part of the repetition)
    walk = repetition(rng, 40, base=base + 0.5)[0]
    still = walk if lead == "walk" else np.repeat(ref[:1], 40, axis=0)
    stream = np.concatenate([still, *parts, walk[::-1]])
    stream = stream + rng.normal(0, 0.002, stream.shape)
    stream /= np.linalg.norm(stream, axis=-1, keepdims=True)
    template = cycle_template(resampled(ref, 50), "squat", CHANNELS, 30.0)
    counter = RepetitionCounter([template])
    for f in stream:
        counter.push(f)
    res = counter.finish()
    if n_reps < CounterConfig().min_repeats:  # a lone repetition is no pattern yet
        assert res.count == 0 and res.action == NO_ACTION
        counter = RepetitionCounter([template], CounterConfig(min_repeats=1))
        for f in stream:
            counter.push(f)
        res = counter.finish()
    assert res.count == n_reps and res.action == "squat"
    for (s, e), (ts, te) in zip(res.intervals["squat"], truth, strict=True):
        inter = min(e, te + 40) - max(s, ts + 40) + 1
        assert inter / ((e - s + 1) + (te - ts + 1) - inter) >= 0.7


def test_standing_still_or_nobody_in_view_counts_nothing(rng):
    ref, _ = repetition(rng, 60)
    template = cycle_template(ref, "squat", CHANNELS, 30.0)
    counter = RepetitionCounter([template])
    still = np.repeat(ref[15:16], 300, axis=0)
    still[100:200] = np.nan
    for f in still:
        u = counter.push(f)
    assert u.missing is False and counter.finish().count == 0
    empty = RepetitionCounter([template])
    assert empty.finish().count == 0  # nothing pushed: no repetition, no hang


def test_the_action_is_the_chain_that_fits(rng):
    refs = [repetition(rng, n)[0] for n in (50, 70, 60)]
    tm = [cycle_template(r, a, CHANNELS, 30.0)
          for r, a in zip(refs, ("a", "b", "c"), strict=True)]
    for k in range(3):
        counter = RepetitionCounter(tm)
        for f in np.concatenate([resampled(refs[k], 55)] * 5):
            u = counter.push(f)
        res = counter.finish()
        assert res.action == "abc"[k] == u.action
        assert res.count == 5


def test_mirrored_templates_count_the_other_side(rng):
    ref, _ = repetition(rng, 60)
    mirrored = mirror_image(ref, CHANNELS)
    np.testing.assert_allclose(mirror_image(mirrored, CHANNELS), ref)
    # a person filmed the other way round: the mirror image as a second template
    template = cycle_template(ref, "raise", CHANNELS, 30.0)
    other = cycle_template(mirrored, "raise", CHANNELS, 30.0)
    for stream in (ref, mirrored):
        counter = RepetitionCounter([template, other])
        for f in np.concatenate([stream] * 4):
            counter.push(f)
        assert counter.finish().count == 4


def test_a_template_from_the_streams_own_period_counts_it(rng):
    ref, _ = repetition(rng, 48)
    stream = np.concatenate([resampled(ref, int(48 * s)) for s in rng.uniform(0.9, 1.1, 8)])
    t = period_template(stream, "x", CHANNELS, 30.0, 20, 120)
    assert abs(t.n_frames - 48) <= 4
    counter = RepetitionCounter([t])
    for f in stream:
        counter.push(f)
    assert abs(counter.finish().count - 8) <= 1  # the cut may split the first and last
    assert period_template(stream[:39], "x", CHANNELS, 30.0, 20, 120) is None  # < 2 x 20


def test_repetition_costs_add_up_to_the_path(rng):
    """Each counted repetition's cost (the kernel's nodes) and the filler's frames make
    up the best path's whole cost."""
    ref, base = repetition(rng, 40)
    walk = repetition(rng, 30, base=base + 0.5)[0]
    stream = np.concatenate([walk, *(resampled(ref, n) for n in (35, 50, 44)), walk[::-1]])
    template = cycle_template(ref, "x", CHANNELS, 30.0)
    counter = RepetitionCounter([template], CounterConfig().without_rejection())
    for f in stream:
        counter.push(f)
    reps = counter._path_of(counter.fnd[0])
    assert len(reps) == 3
    in_reps = sum(e - s + 1 for s, e, *_ in reps)
    total = sum(c for _, _, c, _ in reps) + counter.fill[0] * (len(stream) - in_reps)
    np.testing.assert_allclose(counter.fd[0], total, rtol=1e-9)


def count_of(stream, templates, config):
    counter = RepetitionCounter(templates, config)
    for f in stream:
        counter.push(f)
    return counter.finish()


def test_movement_unlike_the_template_is_not_counted(rng):
    """Another movement under a generous filler (the template's, on other channels), or
    the template's movement with the whole body shaking, fits the chain but is no
    evidence: counted 0, action "none"."""
    ref, _ = repetition(rng, 40)
    template = cycle_template(ref, "x", CHANNELS, 30.0)
    other = np.concatenate([np.roll(ref, 1, axis=1)] * 5)
    generous = CounterConfig(filler=20.0, max_travel=0.0, min_repeats=1)  # max_cost alone
    assert count_of(other, [template], generous.without_rejection()).count >= 1
    res = count_of(other, [template], generous)
    assert (res.count, res.action) == (0, NO_ACTION)
    shaking = np.concatenate([ref] * 5) + rng.normal(0, 0.05, (200, K, 4)) * [0, 1, 1, 0]
    shaking /= np.linalg.norm(shaking, axis=-1, keepdims=True)
    assert count_of(shaking, [template], CounterConfig().without_rejection()).count >= 4
    assert count_of(shaking, [template], CounterConfig()).count == 0
    # the same repetitions as they are count under every rejection
    assert count_of(np.concatenate([ref] * 5), [template], CounterConfig()).count == 5


def test_a_repetition_longer_than_max_length_templates_is_none(rng):
    ref, _ = repetition(rng, 30)
    template = cycle_template(ref, "x", CHANNELS, 30.0)
    for slow, counted in ((3.5, 3), (5.0, 0)):  # default max_length 4
        stream = np.concatenate([resampled(ref, int(30 * slow))] * 3)
        assert count_of(stream, [template], CounterConfig().without_rejection()).count == 3
        assert count_of(stream, [template], CounterConfig()).count == counted


def test_negatives_reject_what_another_action_matches_as_well(rng):
    """`negatives`: where another action's template fits an action's template as well
    as the stream does (here: the same movement under two names), nothing counts; an
    action with no look-alike loaded counts as without them."""
    ref, _ = repetition(rng, 40)
    stream = np.concatenate([ref] * 5) + rng.normal(0, 0.005, (200, K, 4))
    stream /= np.linalg.norm(stream, axis=-1, keepdims=True)
    twins = [cycle_template(ref, a, CHANNELS, 30.0) for a in ("a", "b")]
    other = cycle_template(repetition(rng, 50)[0], "c", CHANNELS, 30.0)
    on = CounterConfig(negatives=1.0)
    assert count_of(stream, twins, CounterConfig()).count == 5
    res = count_of(stream, twins, on)
    assert (res.count, res.action) == (0, NO_ACTION)
    assert count_of(stream, [twins[0], other], on).counts["a"] == 5


@pytest.mark.parametrize("bad", [{"filler": 0}, {"max_tempo": 0}, {"end_share": 2},
                                 {"weights": "heavy"}, {"filler": float("nan")},
                                 {"max_cost": -1}, {"max_travel": 0.1},
                                 {"min_repeats": 0}, {"negatives": -0.5},
                                 {"max_length": 0.5}])
def test_counter_settings_are_checked(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        CounterConfig.from_dict(bad, "counter")


# landmarks --------------------------------------------------------------------------


BODY_POSE = np.random.default_rng(7).uniform(0.2, 0.8, (33, 3))


def squat_points(rng, n_reps=5, period=45, lead=20):
    """MediaPipe-like landmarks (T, 33, 3) of someone squatting: hips, knees and
    shoulders go down and up, arms forward; every repetition (start, end)."""
    # one person's build and the camera's angle, varied a little from person to person
    base = BODY_POSE + rng.normal(0, 0.01, (33, 3))
    down = np.zeros((33, 3))
    for name, dy in (("left_hip", 0.25), ("right_hip", 0.25), ("left_shoulder", 0.2),
                     ("right_shoulder", 0.2), ("nose", 0.2), ("left_knee", 0.08),
                     ("right_knee", 0.08), ("left_wrist", 0.15), ("right_wrist", 0.15)):
        down[MEDIAPIPE.index(name), 1] = dy
    frames, truth, t = [np.repeat(base[None], lead, axis=0)], [], lead
    for _ in range(n_reps):
        n = int(period * rng.uniform(0.8, 1.25))
        phase = (1 - np.cos(np.linspace(0, 2 * np.pi, n))) / 2
        frames.append(base + phase[:, None, None] * down)
        truth.append((t, t + n - 1))
        t += n
    frames.append(np.repeat(base[None], lead, axis=0))
    pts = np.concatenate(frames) + rng.normal(0, 0.002, (t + lead, 33, 3))
    return pts * [640, 480, 640], truth


def test_normalised_is_min_max_per_frame_and_idempotent(rng):
    pts, _ = squat_points(rng)
    p = normalised(pts)
    np.testing.assert_allclose(np.nanmin(p, axis=1), 0, atol=1e-12)
    np.testing.assert_allclose(np.nanmax(p, axis=1), 1, atol=1e-12)
    np.testing.assert_allclose(normalised(p), p, atol=1e-12)
    pts[3] = 0.0                                   # nobody in view
    pts[4, :, :] = np.nan
    q, ch = landmark_frames(pts)
    assert np.isnan(q[3]).all() and np.isnan(q[4]).all() and np.isfinite(q[5]).all()
    assert len(ch) == K and q.shape == (len(pts), K, 4)


def test_visibility_below_the_floor_is_missing(rng):
    pts, _ = squat_points(rng, 1)
    vis = np.ones(pts.shape[:2] + (1,))
    vis[:, MEDIAPIPE.index("left_wrist")] = 0.1
    q = channel_values(np.concatenate([pts, vis], axis=-1), CHANNELS)
    k = [c.name for c in CHANNELS].index("left_wrist")
    assert np.isnan(q[:, k]).all() and np.isfinite(np.delete(q, k, axis=1)).all()


def test_directions_are_unit_and_scale_free(rng):
    pts, _ = squat_points(rng, 1)
    opts = LandmarkOptions(representation="directions", dims=3)
    a, ch = landmark_frames(pts, opts=opts)
    b, _ = landmark_frames(pts * 3.0 + 7.0, opts=opts)
    np.testing.assert_allclose(a, b, atol=1e-9)
    assert all(">" in c.name for c in ch)


@given(st.lists(st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True),
                          st.text(max_size=3), st.booleans(),
                          st.lists(st.floats(allow_nan=True), max_size=5)),
                max_size=40))
def test_any_landmark_line_is_read_or_refused_in_one_line(doc):
    for line in (doc, {"landmarks": doc}, {"time": 1}):
        try:
            out = landmark_line(line, "line 1")
        except ValueError as exc:
            assert "\n" not in str(exc) and str(exc).startswith("line 1")
            continue
        assert out is None or out.shape == (33, 4)


def test_stream_lines_of_landmarks_become_the_templates_channels(rng):
    pts, _ = squat_points(rng, 1)
    want = channel_values(pts[:1], CHANNELS)[0]
    for doc in (pts[0].tolist(), {"landmarks": pts[0].tolist()},
                {"landmarks": dict(zip(MEDIAPIPE, pts[0].tolist(), strict=True))}):
        got = parse_frame(json.dumps(doc), K, 1, CHANNELS)
        np.testing.assert_allclose(got, want, atol=1e-12)
    for nobody in ("null", "[]", '{"landmarks": null}'):  # nobody in view: as the docs say
        assert np.isnan(parse_frame(nobody, K, 1, CHANNELS)).all()


def write_videos(folder: Path, rng, n=3):
    """Landmark videos in every layout the reader takes, with a repetition table."""
    folder.mkdir(parents=True, exist_ok=True)
    rows, truth = [], {}
    for i in range(n):
        pts, reps = squat_points(rng, 4 + i)
        name = f"p{i}_squats"
        if i == 0:
            np.save(folder / f"{name}.npy", pts)
        elif i == 1:
            cols = {f"{lm}_{ax}": pts[:, k, a] for k, lm in enumerate(MEDIAPIPE)
                    for a, ax in enumerate("xyz")}
            pd.DataFrame({"time": np.arange(len(pts)) / 30.0, **cols}).to_csv(
                folder / f"{name}.csv", index=False)
        else:
            with open(folder / f"{name}.jsonl", "w") as fh:
                for t, p in enumerate(pts):
                    fh.write(json.dumps({"time": t / 30.0, "landmarks": p.tolist()}) + "\n")
        truth[name] = reps
        rows += [(name, s, e, "squat") for s, e in reps]
    pd.DataFrame(rows, columns=["recording", "start", "end", "label"]).to_csv(
        folder.parent / "reps.csv", index=False)
    return truth


def test_every_layout_reads_to_the_same_frames(tmp_path, rng):
    pts, _ = squat_points(rng, 2)
    np.save(tmp_path / "a.npy", pts)
    np.savez(tmp_path / "b.npz", landmarks=pts)
    cols = {f"{lm}_{ax}": pts[:, k, a] for k, lm in enumerate(MEDIAPIPE)
            for a, ax in enumerate("xyz")}
    pd.DataFrame(cols).to_csv(tmp_path / "c.csv", index=False)
    with open(tmp_path / "d.jsonl", "w") as fh:
        for p in pts:
            fh.write(json.dumps(p.tolist()) + "\n")
    r = reader("landmarks")
    takes = r.takes(tmp_path, ReadOptions(frame_rate=30.0))
    assert len(takes) == 4
    for t in takes[1:]:
        np.testing.assert_allclose(t.frames, takes[0].frames, atol=1e-9)
    assert not takes[0].rest_relative


@pytest.mark.parametrize("name,content,match", [
    ("a.npy", "array3", "shape"),
    ("b.csv", "left_wrist_x,left_wrist_y\n1,2\n", "no column|landmark"),
    ("c.jsonl", "[1, 2]\n[1, 2]\n", "line 1"),
    ("d.jsonl", "{not json\n", "line 1"),
    ("e.npz", "not a zip", "e.npz"),
])
def test_bad_landmark_files_are_one_line_exit_2(tmp_path, capsys, name, content, match):
    path = tmp_path / name
    (tmp_path / "reps.csv").write_text(f"recording,start,end,label\n{name.split('.')[0]},0,5,x\n")
    if content == "array3":
        np.save(path, np.zeros((10, 12, 3)))
    else:
        path.write_text(content)
    code = main(["ingest", "--format", "landmarks", str(path), str(tmp_path / "out"),
                 "--annotations", str(tmp_path / "reps.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and name in err, err
    assert pytest.importorskip("re").search(match, err), err


def test_a_new_user_counts_by_commands_alone(tmp_path, rng, capsys):
    """docs/camera-pose.md's route on synthetic files: landmark files and a repetition
    table -> ingest -> templates-from one person -> monitor --count on another's stream
    of landmark lines."""
    truth = write_videos(tmp_path / "videos", rng)
    assert main(["ingest", "--format", "landmarks", str(tmp_path / "videos"),
                 str(tmp_path / "data"), "--annotations", str(tmp_path / "reps.csv"),
                 "--frame-rate", "30"]) == 0
    assert main(["templates-from", str(tmp_path / "data" / "executions" / "squat"),
                 str(tmp_path / "templates.json"), "--recordings", "p0_squats"]) == 0
    capsys.readouterr()
    assert main(["monitor", str(tmp_path / "templates.json"),
                 str(tmp_path / "videos" / "p2_squats.jsonl"), "--count"]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    last = lines[-1]
    assert last["event"] == "counts" and last["action"] == "squat"
    assert last["count"] == len(truth["p2_squats"])
    events = [x for x in lines if x.get("event") == "repetition"]
    assert len(events) >= len(truth["p2_squats"]) - 1
    capsys.readouterr()
    assert main(["monitor", str(tmp_path / "templates.json"),
                 str(tmp_path / "videos" / "p1_squats.csv"), "--count", "--format",
                 "landmarks"]) == 0
    last = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert last["count"] == len(truth["p1_squats"])
    assert main(["monitor", str(tmp_path / "templates.json"), "--count",
                 "--set", "filler=-1"]) == 2


REPCOUNT = Path(os.environ.get("WOOEDTW_REPCOUNT", Path(__file__).resolve().parents[2]
                               / "shared" / "data" / "repcount-pose"))


@pytest.mark.skipif(not (REPCOUNT / "test_poses_f16.npz.xz").is_file(),
                    reason=f"RepCount-A pose data not found at {REPCOUNT}")
def test_repcount_study_keeps_its_figures(tmp_path):
    """The counting study on the 102 real videos: the published figures of
    reports/repcount stay (a change that loses counts fails here)."""
    from wooedtw.study.counting import study_of_config

    cfg = {"landmarks": str(REPCOUNT / "test_poses_f16.npz.xz"),
           "annotations": str(REPCOUNT / "repcount_a_annotations.csv")}
    tables = study_of_config(cfg, tmp_path, progress=lambda s: None)
    head = tables["headline"].set_index(["protocol", "action_given", "rejection"])
    for rejection in ("on", "off"):
        assert head.loc[("own first", "true", rejection), "MAE"] <= 0.235
        assert head.loc[("own first", "true", rejection), "OBO"] >= 0.6
        assert head.loc[("own first", "true", rejection), "F1"] >= 0.8
    assert len(tables["counts"].video.unique()) == 102
    # movement it was not shown: the rejection keeps stretches with no repetition at 0
    # and names most videos of an action without templates "none"
    quiet = tables["no_repetition"].set_index(["rejection", "part"])
    assert quiet.loc[("on", "all"), "counted_0"] >= 0.9 > quiet.loc[("off", "all"), "counted_0"]
    assert quiet.loc[("on", "all"), "stretches"] == 64
    unseen = tables["leave_one_action_out"].set_index(["rejection", "action"])
    assert unseen.loc[("on", "all"), "per_true_repetition"] <= 0.21
    assert unseen.loc[("on", "all"), "named_none"] >= 0.5
    assert (tmp_path / "figures" / "counting.png").stat().st_size > 0
    assert (tmp_path / "figures" / "counting.csv").is_file()


def test_counting_monitor_counts_what_finish_counts(rng):
    """Repetitions the path completes but that move less than `min_travel` of the way
    the template does (here a jittery template against the smooth movement) are none at
    the end; the per-frame lines and events of `CountingMonitor` say so too (it raised
    IndexError when the path's own count rose)."""
    ref, _ = repetition(rng, 60)
    noisy = ref + rng.normal(0, 0.03, ref.shape)
    noisy /= np.linalg.norm(noisy, axis=-1, keepdims=True)
    for template in (noisy, ref):
        mon = CountingMonitor([cycle_template(template, "squat", CHANNELS, 30.0)])
        lines = [mon.push(f) for f in np.concatenate([ref] * 4)]
        final = mon.finish().as_dict()
        events = [x.event.as_dict() for x in lines if x.event is not None]
        # the count rises by one repetition at a time, once `min_repeats` have counted
        first = events[0]["count"] if events else 1
        assert 1 <= first <= CounterConfig().min_repeats
        assert [e["count"] for e in events] == list(range(first, first + len(events)))
        assert all([e["start"], e["end"]] in final["intervals"]["squat"] for e in events)
        assert max(x.as_dict()["count"] for x in lines) <= final["count"]
    assert final["count"] == 4 and len(events) >= 2  # the smooth template counts them


def test_counting_monitor_interface(rng):
    ref, _ = repetition(rng, 40)
    mon = CountingMonitor([cycle_template(ref, "x", CHANNELS, 30.0)])
    for f in np.concatenate([ref] * 3):
        line = mon.push(f)
    assert set(line.as_dict()) == {"t", "action", "count", "phase", "missing"}
    assert mon.finish().as_dict()["count"] == 3
    mon.reset()
    assert mon.finish().as_dict()["count"] == 0
    counter = RepetitionCounter([cycle_template(ref, "x", CHANNELS, 30.0)])
    stream = np.concatenate([ref[:10]] + [ref] * 3)
    runs = []
    for _ in range(2):  # a reset counter counts a stream as a new one does
        for f in stream:
            counter.push(f)
        runs.append(counter.finish())
        counter.reset()
    assert runs[0] == runs[1] and runs[0].count == 3
