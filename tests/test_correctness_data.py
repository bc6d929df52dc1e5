"""Correct and incorrect executions as data: UI-PRMD's incorrect files, zero-filled
triples as missing, and the synthetic generator's faulty squats."""

import numpy as np
import pytest
from conftest import UIPRMD, needs_uiprmd

from wooedtw.data import recording, synth
from wooedtw.data.readers import uiprmd
from wooedtw.data.rotations import angle_deg, fill_missing


def test_fill_missing_interpolates_short_gaps_and_holds_long_ones():
    q = np.tile([1.0, 0, 0, 0], (12, 3, 1))
    q[:, 1] = [np.cos(0.1), np.sin(0.1), 0, 0]
    q[4:6, 0] = np.nan  # short inner gap: interpolated
    q[:5, 1] = np.nan  # at the start: held at the first valid frame
    q[:, 2] = np.nan  # never seen: identity, all held
    out, held = fill_missing(q, max_gap=3)
    assert np.isfinite(out).all()
    assert not held[:, 0].any() and np.allclose(out[4:6, 0], [1, 0, 0, 0])
    assert held[:5, 1].all() and not held[5:, 1].any()
    assert np.allclose(out[:5, 1], q[5, 1])
    assert held[:, 2].all() and np.allclose(out[:, 2], [1, 0, 0, 0])
    q2 = q.copy()
    q2[2:9, 0] = np.nan  # 7 > max_gap: held, not bridged
    _, held2 = fill_missing(q2, max_gap=3)
    assert held2[2:9, 0].all() and held2[:, 0].sum() == 7


def test_synthetic_incorrect_squats_keep_the_correct_ones_and_show_their_fault():
    cfg = synth.SquatConfig(n_subjects=4, n_recordings=8, incorrect_reps=4)
    plain = synth.generate(cfg)
    both = synth.generate(cfg, correctness="both")
    assert all(r.correct is None for r in plain)
    assert [r.correct for r in both].count(False) == 16
    for a, b in zip(plain, both.recordings[:8], strict=True):  # the correct ones unchanged
        assert a.id == b.id and np.array_equal(a.rotations, b.rotations)
    wrong = [r for r in both if r.correct is False]
    assert {synth.fault_of(r) for r in wrong} == set(synth.FAULTS)
    assert {r.subject for r in wrong} == set(plain.subjects)
    joints = list(both.joint_names)

    def at_bottom(r, joint):  # rotation of a joint in the middle of 'is down'
        mid = np.flatnonzero(r.segments == 2)[len(np.flatnonzero(r.segments == 2)) // 2]
        return angle_deg(r.rotations[mid, joints.index(joint)])

    ok = [r for r in both if r.correct]
    knee_ok = np.median([at_bottom(r, "l_shin") for r in ok])
    for r in wrong:
        if synth.fault_of(r) == "shallow":  # less knee flexion at the bottom
            assert at_bottom(r, "l_shin") < 0.75 * knee_ok
    with pytest.raises(ValueError, match="correctness"):
        synth.generate(cfg, correctness="wrong")
    with pytest.raises(ValueError, match="no incorrect squats"):
        synth.generate(synth.SquatConfig(
            n_subjects=2, n_recordings=2, shallow_share=(0, 0), valgus_deg=(0, 0),
            heel_lift_deg=(0, 0), trunk_forward_deg=(0, 0)), correctness="incorrect")


def test_correct_labels_and_missing_masks_survive_save_and_load(tmp_path):
    cfg = synth.SquatConfig(n_subjects=2, n_recordings=2, incorrect_reps=1)
    ds = synth.generate(cfg, correctness="both")
    r = ds.recordings[0]
    mask = np.zeros(r.rotations.shape[:2], dtype=bool)
    mask[3:7, 2] = True
    ds = recording.Dataset(ds.action, ds.joint_names, ds.segment_names,
                           (recording.Recording(r.id, r.rotations, r.segments, r.subject,
                                                r.frame_rate, r.source, missing=mask,
                                                correct=True),) + ds.recordings[1:])
    back = recording.load(recording.save(ds, tmp_path / "ds"))
    assert [x.correct for x in back] == [x.correct for x in ds]
    assert np.array_equal(back.recordings[0].missing, mask)
    assert back.recordings[1].missing is None
    man = (tmp_path / "ds" / "manifest.csv").read_text().splitlines()
    assert man[0].endswith(",correct") and man[1].endswith(",true")


@needs_uiprmd
def test_uiprmd_incorrect_executions_are_labelled_and_refusals_reported():
    heard = []
    opt = uiprmd.UIPRMDOptions(movement="m01", correctness="incorrect", min_share=0.95)
    ds = uiprmd.read_uiprmd(UIPRMD, opt, report=heard.append)
    assert len(ds) == 99 and all(r.correct is False for r in ds)
    assert all(r.id.endswith("_inc") for r in ds)
    assert ds.excluded[0][0] == "m01_s07_e04_inc" and "no return" in ds.excluded[0][1]
    assert any("m01_s07_e04_inc" in h for h in heard)
    with pytest.raises(ValueError, match=r"m01: 1 of 100 recordings \(1%\) cannot be"):
        uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement="m01",
                                                        correctness="incorrect"))
    both = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(
        movement="m05", correctness="both"))
    assert [r.correct for r in both].count(True) == 100
    assert [r.correct for r in both].count(False) == 100


@needs_uiprmd
def test_uiprmd_zero_filled_triples_are_missing_not_angles():
    ds = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement="m03"))
    r = ds["m03_s01_e05"]  # 'Left foot' is zero-filled throughout in subject 1's lunges
    k = ds.joint_names.index("Left foot")
    assert r.missing is not None and r.missing[:, k].all()
    assert r.missing[:, [j for j in range(len(ds.joint_names)) if j != k]].sum() == 0
    inc = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(
        movement="m03", correctness="incorrect", min_share=0.95))
    legs = [ds.joint_names.index(n) for n in ("Left femur", "Right tibia")]
    assert inc["m03_s10_e01_inc"].missing[:, legs].all()
    full = ds["m03_s04_e01"]
    assert full.missing is None


@needs_uiprmd
def test_uiprmd_kinect_is_a_sensor_of_the_same_source():
    ds = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement="m01", sensor="kinect"))
    assert len(ds) == 100 and ds.joint_names == uiprmd.KINECT_18
    r = ds.recordings[0]
    assert r.frame_rate == 30.0 and 40 <= r.n_frames <= 140
    assert r.signal_label == "Spine base y (mm)"
    drop = np.median([np.nanmax(x.signal) - np.nanmin(x.signal) for x in ds])
    assert 300 < drop < 800  # a deep squat drops the pelvis by decimetres, in mm
    # the constant triples (neck, head tip, feet) are left out; the knees flex
    knee = ds.joint_names.index("Left knee")
    assert np.median([angle_deg(x.rotations[:, knee]).max() for x in ds]) > 60
    vicon = uiprmd.read_uiprmd(UIPRMD)
    assert {x.id for x in vicon} == {x.id for x in ds}  # the same repetitions
    with pytest.raises(ValueError, match="sensor: must be one of vicon, kinect"):
        uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(sensor="xbox"))
    with pytest.raises(ValueError, match="unknown UI-PRMD Kinect joint names"):
        uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(sensor="kinect",
                                                        joints=("Pelvis",)))
