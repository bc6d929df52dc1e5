"""The assessor: features of a repetition's alignment, the linear model stored as numbers,
feedback in words, and the study's protocol on synthetic correct and faulty squats."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation
from sklearn.metrics import balanced_accuracy_score, confusion_matrix, roc_auc_score

from wooedtw.data import synth
from wooedtw.data.rotations import from_wxyz, to_wxyz
from wooedtw.data.skeleton import SQUAT_SKELETON
from wooedtw.live import Assessor, FeatureMaker, LinearModel, align_repetition
from wooedtw.live.repetition_features import free_features, rotvec_deg
from wooedtw.live.template import Template
from wooedtw.study.assessment import (
    AssessmentConfig,
    assess_action,
    balanced_threshold,
    metrics_of,
    summarise,
)
from wooedtw.study.folds import make_folds


@pytest.fixture(scope="module")
def squats():
    cfg = synth.SquatConfig(n_subjects=10, n_recordings=30, incorrect_reps=3)
    return synth.generate(cfg), synth.generate(cfg, correctness="incorrect")


def _template(ds, rid, mirror=False):
    r = ds[rid]
    return Template(ds.action, r.rotations, np.asarray(r.segments), ds.segment_names,
                    ds.joint_names, np.ones(len(ds.joint_names)), r.frame_rate, rid, True,
                    mirror)


def _bend(rec, joint, degrees, segment, names):
    """The recording with `joint` turned `degrees` further about its x axis (the synthetic
    skeleton's flexion axis) in the frames of `segment`."""
    q = rec.rotations.copy()
    k = names.index(joint)
    on = np.asarray(rec.segments) == segment
    extra = Rotation.from_rotvec(np.tile([np.radians(degrees), 0, 0], (on.sum(), 1)))
    q[on, k] = to_wxyz(from_wxyz(q[on, k]) * extra)
    return q


def test_a_repetition_against_itself_has_no_deviation(squats):
    ok, _ = squats
    rid = ok.recordings[0].id
    t = _template(ok, rid)
    maker = FeatureMaker(t)
    x = maker.features(align_repetition(t, ok[rid].rotations))
    names = np.array(maker.names)
    assert len(x) == len(names)
    kind = np.array([n.split("|")[0] for n in names])
    assert np.abs(x[np.isin(kind, ["dev", "dist", "rom"])]).max() < 1e-4  # degrees
    assert np.abs(x[kind == "time"]).max() < 1e-9 and abs(x[-1]) < 1e-9


def test_a_known_extra_bend_is_found_where_it_was_made(squats):
    ok, _ = squats
    ref, other = ok.recordings[0], ok.recordings[0]
    t = _template(ok, ref.id)
    maker = FeatureMaker(t)
    names = list(ok.joint_names)
    bent = _bend(other, "l_shin", 25.0, 2, names)  # shin flexion is negative here
    x = maker.features(align_repetition(t, bent))
    s_n, k = len(t.segment_names), len(names)
    dev = x[: s_n * k * 3].reshape(s_n, k, 3)
    j = names.index("l_shin")
    # 'is down', x (flexion); a few of the segment's pairs meet frames just outside it
    assert dev[2, j, 0] == pytest.approx(25.0, abs=3.0)
    rest = np.delete(dev.reshape(-1), np.ravel_multi_index((2, j, 0), dev.shape))
    assert np.abs(rest).max() < 8.0  # elsewhere small (only the path around it moves)
    # the feedback names it, in words, against a spread of 2 degrees everywhere
    a = Assessor(t, LinearModel(np.zeros(len(x)), np.zeros(len(x)), np.ones(len(x)),
                                np.zeros(len(x)), 0.0),
                 np.zeros((s_n, k, 3)), np.full((s_n, k, 3), 2.0),
                 ("flexion", "twist", "abduction"))
    fb = a.feedback(x, n=3)
    assert fb[0].joint == "l_shin" and fb[0].segment == "is down" and fb[0].axis == "flexion"
    assert fb[0].text == (f"l_shin, is down: {dev[2, j, 0]:.0f} deg less flexion than the "
                          "reference")


def test_held_frames_never_enter_a_joints_features(squats):
    ok, _ = squats
    rid = ok.recordings[0].id
    t = _template(ok, rid)
    maker = FeatureMaker(t)
    names = list(ok.joint_names)
    q = _bend(ok[rid], "r_foot", 40.0, 2, names)
    k = names.index("r_foot")
    held = np.zeros(q.shape[:2], dtype=bool)
    held[np.asarray(ok[rid].segments) == 2, k] = True  # the bent part is 'unmeasured'
    x = maker.features(align_repetition(t, q, held))
    s_n = len(t.segment_names)
    dev = x[: s_n * len(names) * 3].reshape(s_n, len(names), 3)
    assert np.nanmax(np.abs(dev[:, k])) < 3.0  # the 40 degrees are never seen
    held[np.isin(ok[rid].segments, [1, 2, 3]), k] = True
    x = maker.features(align_repetition(t, q, held))
    dev = x[: s_n * len(names) * 3].reshape(s_n, len(names), 3)
    assert np.isnan(dev[2, k]).all() and np.isfinite(np.delete(dev, k, axis=1)).all()
    mostly = np.zeros(q.shape[:2], dtype=bool)
    mostly[:, k] = True
    al = align_repetition(t, q, mostly)
    assert not al.used[k]
    x2 = maker.features(al)
    assert np.isnan(x2[: s_n * len(names) * 3].reshape(s_n, len(names), 3)[:, k]).all()
    assert np.isnan(free_features(q, 120.0, mostly)[3 * k: 3 * k + 3]).all()


def test_the_mirrored_execution_is_aligned_to_the_mirrored_side(squats):
    ok, _ = squats
    rid = ok.recordings[0].id
    t = _template(ok, rid, mirror=True)
    other_side = t.mirrored(ok[rid].rotations)
    al = align_repetition(t, other_side)
    assert al.mirrored
    x = FeatureMaker(t).features(al)
    assert np.abs(x[: 5 * 19 * 3]).max() < 1e-4


def test_rotvec_deg_is_sign_invariant():
    q = to_wxyz(Rotation.from_rotvec([[0.3, -0.2, 0.1]]))
    assert np.allclose(rotvec_deg(q), rotvec_deg(-q))
    assert np.allclose(rotvec_deg(q), np.degrees([[0.3, -0.2, 0.1]]))


def test_linear_model_equals_the_fitted_sklearn_pipeline_and_survives_json(rng):
    from sklearn.impute import SimpleImputer
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    x = rng.normal(size=(80, 6))
    y = x[:, 0] + 0.5 * rng.normal(size=80) > 0
    x[rng.random(x.shape) < 0.1] = np.nan
    groups = np.repeat(np.arange(8), 10)
    m = LinearModel.fit(x, y, groups, seed=1)
    pipe = make_pipeline(SimpleImputer(strategy="median", keep_empty_features=True),
                         StandardScaler(), LogisticRegression(
                             C=m.C, class_weight="balanced", max_iter=5000, random_state=1))
    pipe.fit(x, y.astype(int))
    assert np.allclose(m.probability(x), pipe.predict_proba(x)[:, 1], atol=1e-9)
    back = LinearModel.from_dict(json.loads(json.dumps(m.as_dict())))
    assert np.array_equal(back.probability(x), m.probability(x))
    with pytest.raises(ValueError, match="correct and incorrect"):
        LinearModel.fit(x, np.zeros(80, bool), groups)


def test_threshold_and_metrics_agree_with_sklearn(rng):
    score = rng.normal(size=60)
    y = score + rng.normal(size=60) > 0.3
    c = balanced_threshold(score, y)
    best = max(balanced_accuracy_score(y, score >= s) for s in score)
    assert balanced_accuracy_score(y, score >= c) == pytest.approx(best)
    table = pd.DataFrame({"correct": ~y, "p_incorrect": 1 / (1 + np.exp(-score)),
                          "judged_correct": score < c})
    m = metrics_of(table)
    tn, fp, fn, tp = confusion_matrix(y, score >= c).ravel()
    assert (m["tp"], m["fn"], m["fp"], m["tn"]) == (tp, fn, fp, tn)
    assert m["roc_auc"] == pytest.approx(roc_auc_score(y, score))
    assert m["balanced_accuracy"] == pytest.approx(balanced_accuracy_score(y, score >= c))


def test_assessment_protocol_on_synthetic_faults(squats):
    ok, bad = squats
    folds = make_folds(ok, 3, 1)
    from wooedtw.study.layout import FoldWeights
    from wooedtw.study.scoring import choose_reference, training_ids

    plw = FoldWeights(np.ones(19), tuple(ok.joint_names), "plw")
    files = {f: (choose_reference(ok, training_ids(folds, f))[0], plw) for f in range(3)}
    cfg = AssessmentConfig(personal=(1,), c_grid=(0.1,), feedback_sample=2)
    res = assess_action("squat", ok, bad, folds, files, cfg)
    pred = res["predictions"]
    fold_of = dict(zip(folds.subject, folds.fold, strict=True))
    # every test row is of a subject of that fold, each recording once per method
    assert (pred.subject.map(fold_of) == pred.fold).all()
    assert not pred.duplicated(["method", "recording"]).any()
    full = pred[pred.method == "assessor"]
    assert len(full) == len(ok) + len(bad)
    # the personal reference's own repetitions are held out of its test rows
    personal = pred[pred.method == "personal-k1"]
    assert 0 < len(personal) < len(full)
    per_fold, summary, paired = summarise(pred.assign(action="squat"))
    auc = summary.set_index("method").roc_auc
    assert auc["assessor"] > 0.85 and auc["no-alignment"] > 0.5
    assert set(paired.method) == set(summary.method) - {"assessor"}
    # feedback on faults names the joints the fault shows in, most of the time
    fb = res["feedback"]
    first = fb[fb["rank"] == 1].set_index("recording")
    hits = [first.joint[r.id] in synth.FAULTS[synth.fault_of(r)][1]
            for r in bad if r.id in first.index]
    assert len(hits) >= 10 and np.mean(hits) >= 0.6
    assert set(res["curves"].recording) <= set(first.index)


def test_assessor_json_round_trip_and_template_mismatch(squats):
    ok, bad = squats
    t = _template(ok, ok.recordings[0].id)
    maker = FeatureMaker(t)
    reps = list(ok.recordings[1:]) + list(bad)
    x = np.array([maker.features(align_repetition(t, r.rotations)) for r in reps])
    y = np.array([r.correct is False for r in reps])
    a = Assessor.fit(t, x, y, [r.subject for r in reps], grid=(0.1,))
    back = Assessor.from_dict(json.loads(json.dumps(a.as_dict())), t)
    v1, v2 = a.assess(bad.recordings[0].rotations), back.assess(bad.recordings[0].rotations)
    assert v1 == v2 and not v1.correct and v1.feedback
    small = Template(t.action, t.reference[:, :5], t.segments, t.segment_names,
                     t.joint_names[:5], t.weights[:5], t.frame_rate)
    with pytest.raises(ValueError, match="do not fit the template|weights must be 5"):
        Assessor.from_dict(a.as_dict(), small, "file.json")


def test_the_monitor_judges_each_repetition_it_reports(tmp_path, squats):
    from dataclasses import replace

    from wooedtw.fitting import live_metrics as metrics
    from wooedtw.live import Monitor, SessionConfig, make_session, make_template
    from wooedtw.live.assessor import fit_assessor
    from wooedtw.live.monitor import MonitorConfig
    from wooedtw.live.stream import run_stream
    from wooedtw.live.templates_file import load_assessors, load_templates, save_templates

    ok, bad = squats
    both = replace(ok, recordings=tuple(replace(r, correct=True) for r in ok)
                   + bad.recordings)
    weighted = MonitorConfig(detector="weighted")  # synthetic heads and hands roam
    # detection is not under test here (see test_live): the first subject whose session
    # the monitor finds repetitions in, with the person's own squat as the template; the
    # assessor learns from the other subjects only
    for test_subject in ok.subjects:
        train = [s for s in ok.subjects if s != test_subject]
        own = [r.id for r in ok if r.subject == test_subject][0]
        tmpl = make_template(ok, own, np.ones(19), [r.id for r in ok if r.subject in train][:8])
        sess = make_session({"squat": both}, test_subject, SessionConfig(seed=3))
        if len(metrics.run(Monitor([tmpl], weighted), sess)[2]) >= 2:
            break
    assert set(sess.correct) == {True, False}  # the session mixes both
    judge = fit_assessor(replace(tmpl, path_weighting=True), ok, bad, train, grid=(0.1,))
    mon = Monitor([tmpl], weighted, assessors={"squat": judge})
    _, _, events, _ = metrics.run(mon, sess)
    assert len(events) >= 2 and all(e.verdict is not None for e in events)
    for e in events:
        assert set(e.verdict) == {"correct", "p_incorrect", "feedback", "mirrored"}
        assert (e.verdict["p_incorrect"] >= 0.5) == (not e.verdict["correct"])
    matched, _ = metrics.match(sess, events)
    c = metrics.correctness(matched)
    assert c["judged"] == len(matched) > 0 and 0 <= c["correctness_accuracy"] <= 1
    # the templates file carries the assessor; `wooedtw monitor` prints the verdicts
    path = save_templates([tmpl], tmp_path / "t.json", assessors=[judge])
    back = load_assessors(path, load_templates(path)[0])
    assert set(back) == {"squat"} and back["squat"].template.path_weighting
    out = tmp_path / "out.jsonl"
    with out.open("w") as fh:
        lines = (",".join(f"{v:.9f}" for v in f.ravel()) for f in sess.frames)
        run_stream(Monitor(load_templates(path)[0], weighted, assessors=back), lines, fh)
    printed = [json.loads(x) for x in out.read_text().splitlines()]
    reps = [x for x in printed if x.get("event") == "repetition"]
    assert len(reps) == len(events)
    assert [r["verdict"]["correct"] for r in reps] == [e.verdict["correct"] for e in events]
    with pytest.raises(ValueError, match="assessors: no template for"):
        save_templates([replace(tmpl, action="other")], tmp_path / "x.json",
                       assessors=[judge])


def test_stick_figures_keep_their_bones_and_the_gif_has_every_shown_frame(tmp_path, squats):
    from PIL import Image

    from wooedtw.study.animate import SKELETON_ENDS, SKELETON_OFFSETS, animate, synthetic_figure

    ok, bad = squats
    rec, ref = bad.recordings[0], ok.recordings[0]
    fig = synthetic_figure(rec.rotations, ok.joint_names)
    assert fig.plane() == "side"  # a squat moves forward and back, not sideways
    seen = fig.view("side")
    side = np.linalg.norm(seen[:, [b for _, b, _ in fig.bones]]
                          - seen[:, [a for a, _, _ in fig.bones]], axis=-1)
    names = [n for n, _ in SQUAT_SKELETON]
    full = np.array([np.linalg.norm(SKELETON_OFFSETS[names[b]]) if b < len(names) else
                     np.linalg.norm(SKELETON_ENDS[j[0]]) for _, b, j in fig.bones])
    assert (side <= full + 1e-9).all()  # a bone seen from the side: at most its length
    legs = [k for k, (_, b, _) in enumerate(fig.bones) if b < len(names)
            and names[b].endswith(("shin", "foot"))]
    assert np.allclose(side[:, legs].max(axis=0), full[legs], rtol=0.02)  # in the view
    standing = synthetic_figure(np.tile([1.0, 0, 0, 0], (1, 19, 1)), ok.joint_names)
    head, hips = standing.points[0, 4], standing.points[0, 0]
    assert head[1] > hips[1] + 0.5 and abs(head[0] - hips[0]) < 1e-9  # upright
    out = animate(rec.rotations[:60], ref.rotations, np.ones(19), np.asarray(ref.segments),
                  ok.segment_names, ok.joint_names, synthetic_figure(
                      rec.rotations[:60], ok.joint_names), synthetic_figure(
                      ref.rotations, ok.joint_names), tmp_path / "a.gif", frame_rate=120,
                  fps=20)
    assert Image.open(out).n_frames == 10  # every 6th of 60 frames
    # an arm raised sideways is seen from the front; two rows and a caption fit the GIF
    k = ok.joint_names.index("r_upper_arm")
    raise_ = np.tile([1.0, 0, 0, 0], (60, 19, 1))
    angle = np.radians(np.linspace(0, 80, 60))
    raise_[:, k] = np.column_stack([np.cos(angle / 2), 0 * angle, 0 * angle,
                                    np.sin(angle / 2)])  # about z, the forward axis
    arm = synthetic_figure(raise_, ok.joint_names)
    assert arm.plane() == "front"
    two = animate(raise_, ref.rotations, np.ones(19), np.asarray(ref.segments),
                  ok.segment_names, ok.joint_names, arm, synthetic_figure(
                      ref.rotations, ok.joint_names), tmp_path / "b.gif", frame_rate=120,
                  fps=20, view="both", caption="judged incorrect (p incorrect 0.91) - "
                  "Right upper arm, raising: 30 deg more abduction than the reference")
    im = Image.open(two)
    assert im.n_frames == 10 and im.size[1] > Image.open(out).size[1] * 1.5
    with pytest.raises(ValueError, match="--view: must be one of auto, side, front, both"):
        animate(raise_, ref.rotations, np.ones(19), np.asarray(ref.segments),
                ok.segment_names, ok.joint_names, arm, arm, tmp_path / "c.gif", view="top")


def test_a_uiprmd_figure_is_turned_to_face_forward_whichever_way_the_person_stood():
    from wooedtw.data.segmenting import PLUGIN_GAIT_MARKERS
    from wooedtw.study.animate import UIPRMD_POINTS, uiprmd_figure

    pos = np.zeros((3, 39, 3))
    names = list(PLUGIN_GAIT_MARKERS)
    for m in names:  # standing facing -x: the right hip at -y... turned 90 degrees
        pos[:, names.index(m)] = [0.0, 0.0, 1000.0]
    for m, y in (("LASI", 120.0), ("LPSI", 60.0), ("RASI", -120.0), ("RPSI", -60.0)):
        pos[:, names.index(m)] = [0.0, y, 950.0]
    pos[:, names.index("RANK")] = [-300.0, -100.0, 80.0]  # the right foot forward (-x)
    fig = uiprmd_figure(pos, PLUGIN_GAIT_MARKERS)
    keys = list(UIPRMD_POINTS)
    lat = fig.points[0, keys.index("RHIP")] - fig.points[0, keys.index("LHIP")]
    assert lat[0] > 0 and abs(lat[1]) < 1e-9  # the hips' line is x
    ank = fig.points[0, keys.index("RANK")] - fig.points[0, keys.index("RHIP")]
    assert abs(ank[1]) > 250  # the step forward is along the side view's axis
    assert fig.plane() == "side"
