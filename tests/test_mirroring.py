"""Mirroring: the reflection of a skeleton's rotations, stated or estimated."""

import json

import numpy as np
import pytest
from conftest import UIPRMD, random_rotations
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from wooedtw.data import synth
from wooedtw.data.mirroring import (
    AXES,
    SIGNS,
    UIPRMD_VICON_AXES,
    Reflection,
    estimate_reflection,
    partner,
    stated_reflection,
)
from wooedtw.data.readers.uiprmd import UIPRMD_19, UIPRMDOptions, read_uiprmd
from wooedtw.data.recording import load, save
from wooedtw.data.rotations import euler_to_wxyz, from_wxyz, to_wxyz
from wooedtw.data.sides import lead_sides, to_one_side
from wooedtw.data.skeleton import JOINTS, SQUAT_SKELETON
from wooedtw.live.template import Template, make_template, rest_pose
from wooedtw.study.animate import SKELETON_OFFSETS


@pytest.mark.parametrize("axis", AXES[1:])
def test_the_signs_are_the_reflection_s_r_s(rng, axis):
    """Reflecting R in the plane normal to `axis` is S R S: the quaternion keeps its
    component along the axis and negates the other two."""
    q = random_rotations(rng, 50, 1)[:, 0]
    s = np.diag([-1.0 if a == axis else 1.0 for a in "xyz"])
    expect = s @ from_wxyz(q).as_matrix() @ s
    got = from_wxyz(q * SIGNS[axis]).as_matrix()
    np.testing.assert_allclose(got, expect, atol=1e-12)


def test_in_euler_angles_the_x_axis_flips_the_first_and_last_of_yxz(rng):
    """UI-PRMD's clavicles at rest, (69, 11, 25) left and (-69, 5, -17) right: the x
    reflection in YXZ angles is (Y, X, Z) -> (-Y, X, -Z), whatever the angles."""
    angles = rng.uniform(-80, 80, size=(40, 3))
    flipped = euler_to_wxyz(angles * [-1, 1, -1], "YXZ")
    got = euler_to_wxyz(angles, "YXZ") * SIGNS["x"]
    np.testing.assert_allclose(np.abs(np.einsum("tc,tc->t", got, flipped)), 1, atol=1e-12)


def _forward(rotations, names):
    """World positions (T, J, 3) of the synthetic skeleton (as the animation draws it)."""
    legs = ("thigh", "shin", "foot")
    world, pos = {}, {}
    for name, par in SQUAT_SKELETON:
        r = rotations[:, names.index(name)]
        q = from_wxyz(r * [1.0, -1.0, -1.0, 1.0] if name.endswith(legs) else r)
        off = np.asarray(SKELETON_OFFSETS[name])
        if par is None:
            world[name], pos[name] = q, np.tile(off, (len(r), 1))
        else:
            world[name] = world[par] * q
            pos[name] = pos[par] + world[par].apply(off)
    return np.stack([pos[n] for n, _ in SQUAT_SKELETON], axis=1)


def test_a_skeleton_mirrored_by_construction(rng):
    """Any pose of the synthetic skeleton, mirrored by its stated reflection, puts every
    joint where the mirror image (x -> -x) of the original pose has the other side's."""
    names = list(JOINTS)
    q = random_rotations(rng, 30, len(names))
    refl = stated_reflection("synthetic", names)
    p, m = _forward(q, names), _forward(refl.apply(q), names)
    swap = refl.order()
    np.testing.assert_allclose(m, p[:, swap] * [-1.0, 1.0, 1.0], atol=1e-12)
    # the rule before 0.4 (every joint's y axis) does not
    old = Reflection.of(names, "y")
    assert np.abs(_forward(old.apply(q), names) - p[:, swap] * [-1, 1, 1]).max() > 0.1


@given(st.lists(st.sampled_from(AXES), min_size=3, max_size=3), st.integers(0, 2**31))
def test_apply_swaps_the_pairs_and_twice_is_nothing(axes, seed):
    names = ("Pelvis", "Left femur", "Right femur", "Thorax", "Left knee", "Right knee")
    table = {"Pelvis": axes[0] if axes[0] != "none" else "y", "Thorax": "z",
             "Left femur": axes[1], "Right femur": axes[1], "Left knee": axes[2],
             "Right knee": axes[2]}
    refl = Reflection.of(names, table)
    q = random_rotations(np.random.default_rng(seed), 4, len(names))
    m = refl.apply(q)
    np.testing.assert_allclose(refl.apply(m), q, atol=1e-15)
    np.testing.assert_allclose(m[:, 2], q[:, 1] * SIGNS[axes[1]], atol=1e-15)
    np.testing.assert_allclose(m[:, 0], q[:, 0] * SIGNS[table["Pelvis"]], atol=1e-15)


@pytest.mark.parametrize("name, names, expect", [
    ("Left femur", ["Left femur", "Right femur"], "Right femur"),
    ("l_thigh", ["l_thigh", "r_thigh"], "r_thigh"),
    ("lfemur", ["root", "lowerback", "lfemur", "rfemur"], "rfemur"),  # CMU / Acclaim
    ("rhumerus", ["lhumerus", "rhumerus"], "lhumerus"),
    ("lowerback", ["root", "lowerback", "lfemur", "rfemur"], None),
    ("LeftUpLeg", ["Hips", "LeftUpLeg", "RightUpLeg"], "RightUpLeg"),  # BVH (Mixamo)
    ("hip_l", ["hip_l", "hip_r"], "hip_r"),
    ("Left femur", ["Left femur", "Thorax"], None),  # partner not in the selection
])
def test_partner_reads_the_usual_spellings(name, names, expect):
    assert partner(name, names) == expect


def test_estimate_finds_the_synthetic_skeletons_stated_axes():
    ds = synth.generate(synth.SquatConfig(n_subjects=6, n_recordings=18, seed=3))
    refl, table = estimate_reflection([r.rotations for r in ds.recordings], ds.joint_names)
    stated = stated_reflection("synthetic", ds.joint_names)
    # the root is relative to its first frame; every other joint's axis is found
    root = ds.joint_names.index("hips")
    wrong = [(n, a) for k, (n, a) in enumerate(zip(ds.joint_names, refl.axes, strict=True))
             if k != root and a != stated.axes[k]]
    assert not wrong, table.to_string()


def test_bad_axes_are_refused_by_name():
    with pytest.raises(ValueError, match="'w' is not one of"):
        Reflection.of(("Left femur", "Right femur"), "w")
    with pytest.raises(ValueError, match="Left femur .* one axis"):
        Reflection.of(("Left femur", "Right femur"), {"Left femur": "x", "Right femur": "y"})
    with pytest.raises(ValueError, match="no axis for joint 'Right femur'"):
        Reflection.of(("Left femur", "Right femur"), {"Left femur": "x"})
    with pytest.raises(ValueError, match="templates.json: mirror: expected"):
        Reflection.from_dict({"x": 1}, ("a",), "templates.json")


def test_the_reflection_travels_with_data_set_and_template(tmp_path):
    ds = synth.generate(synth.SquatConfig(n_subjects=2, n_recordings=4, seed=1))
    assert ds.mirror().axes == ("x",) * len(JOINTS)
    back = load(save(ds, tmp_path / "ds"))
    assert back.reflection == ds.reflection
    ids = [r.id for r in ds.recordings]
    t = make_template(ds, ids[0], np.ones(len(JOINTS)), ids[1:], mirror=True)
    d = json.loads(json.dumps(t.as_dict()))
    again = Template.from_dict(d, ds.joint_names, "t.json")
    assert again.mirror_rule() == ds.reflection
    del d["mirror_axes"]  # a templates file written before 0.4: the rule of then
    legacy = Template.from_dict(d, ds.joint_names, "t.json")
    assert legacy.mirror_rule().axes == ("y",) * len(JOINTS)


def test_a_data_set_without_a_stated_reflection_estimates_one():
    ds = synth.generate(synth.SquatConfig(n_subjects=4, n_recordings=8, seed=2))
    ds = type(ds)(ds.action, ds.joint_names, ds.segment_names, ds.recordings)
    refl = ds.mirror()
    assert refl.source.startswith("estimated from the standing frames of 8")
    assert sum(a == "x" for a in refl.axes) >= len(JOINTS) - 2


needs_uiprmd = pytest.mark.skipif(not (UIPRMD / "vicon").is_dir(),
                                  reason=f"UI-PRMD not found at {UIPRMD}")


@needs_uiprmd
def test_uiprmd_left_lungers_mirrored_stand_like_right_lungers():
    """m03: s02, s07, s10 lead with the left leg. Mirrored by the stated reflection their
    standing pose costs against a right-lunger's about what another right-lunger's does;
    by the rule before 0.4 it did not (the clavicles alone 0.7)."""
    ds = read_uiprmd(UIPRMD, UIPRMDOptions(movement="m03"))
    left = {"s02", "s07", "s10"}
    rest = {r.id: rest_pose(r.rotations[:30]) for r in ds.recordings}
    new, old = ds.mirror(), Reflection.of(ds.joint_names, "y")
    clav = ds.joint_names.index("Left clavicle")

    def cost(a, b):
        return 1 - np.abs((a * b).sum(-1))

    out = {"right": [], "left": [], "old": [], "new": []}
    for ref in [r for r in ds.recordings if r.subject not in left][::10]:
        for r in ds.recordings:
            if r.subject == ref.subject:
                continue
            x, y = rest[r.id], rest[ref.id]
            if r.subject in left:
                out["left"].append(cost(x, y))
                out["old"].append(cost(old.apply(x), y))
                out["new"].append(cost(new.apply(x), y))
            else:
                out["right"].append(cost(x, y))
    med = {k: np.median(np.mean(v, axis=1)) for k, v in out.items()}
    assert med["new"] < 1.75 * med["right"] < med["left"], med
    assert med["new"] < 0.6 * med["old"], med
    assert np.median(np.array(out["new"])[:, clav]) < 0.05
    assert np.median(np.array(out["old"])[:, clav]) > 0.5


@needs_uiprmd
def test_uiprmd_vicon_axes_are_what_the_estimate_gives():
    """The stated table is the estimate on the two-sided movements' frames and everyone's
    standing frames (Pelvis as a plain joint, not the root)."""
    joints = ("Thorax",) + tuple(j for j in UIPRMD_19 if j != "Thorax")
    frames = []
    for mv in ("m01", "m05"):
        ds = read_uiprmd(UIPRMD, UIPRMDOptions(movement=mv, joints=joints))
        frames += [r.rotations for r in ds.recordings]
    refl, table = estimate_reflection(frames, joints)
    differ = [(j, a, UIPRMD_VICON_AXES[j]) for j, a in zip(joints, refl.axes, strict=True)
              if a != UIPRMD_VICON_AXES[j]]
    assert not differ, table.to_string()


def _leg_raises(n_subjects=4, left=(1, 3)):
    """Synthetic squats turned into right-leg raises (the right thigh flexes a further
    70 degrees at depth), the subjects in `left` doing them with the left leg."""
    from dataclasses import replace

    ds = synth.generate(synth.SquatConfig(n_subjects=n_subjects, n_recordings=2 * n_subjects,
                                          seed=4))
    refl = ds.mirror()
    k = ds.joint_names.index("r_thigh")
    recs = []
    for r in ds.recordings:
        q = r.rotations.copy()
        depth = np.sin(np.linspace(0, np.pi, len(q)))
        raise_ = to_wxyz(Rotation.from_rotvec(np.outer(np.radians(70 * depth), [1, 0, 0])))
        q[:, k] = to_wxyz(from_wxyz(q[:, k]) * from_wxyz(raise_))
        if int(r.subject[-1]) in left:
            q = refl.apply(q)
        recs.append(replace(r, rotations=q))
    return replace(ds, recordings=tuple(recs))


def test_the_leading_side_is_found_and_brought_to_one_side():
    ds = _leg_raises()
    table = lead_sides(ds)
    left = {r.id for r in ds.recordings if int(r.subject[-1]) in (1, 3)}
    assert set(table.loc[table.side == "left", "recording"]) == left
    one, table = to_one_side(ds)
    assert {r.id for r in one.recordings if r.mirrored} == left
    assert all(r.side == ("left" if r.id in left else "right") for r in one.recordings)
    # mirrored back, a left-leg raise is the right-leg raise it was made from
    again = _leg_raises(left=())
    for r in one.recordings:
        np.testing.assert_allclose(np.abs(np.einsum("tkc,tkc->tk", r.rotations,
                                                     again[r.id].rotations)), 1, atol=1e-9)


@needs_uiprmd
@pytest.mark.parametrize("movement, joint, motion", [
    ("m07", "Head", "sideways tilt"),   # the "56 deg of flexion" was a tilt
    ("m07", "Right shoulder", "abduction"),
    ("m03", "Right femur", "flexion"),
])
def test_uiprmd_motion_words_follow_the_markers(movement, joint, motion):
    """On a sample of recordings, the marker angle of the motion (head tilt from the
    left and right head markers, arm abduction from shoulder to elbow in the frontal
    plane, thigh flexion from hip to knee in the sagittal plane) follows the rotation
    component that `motion_words` gives that name."""
    from wooedtw.data.mirroring import motion_words
    from wooedtw.data.segmenting import PLUGIN_GAIT_MARKERS as M
    from wooedtw.data.segmenting import SegmentSignal
    from wooedtw.live.repetition_features import AXES_UIPRMD
    from wooedtw.live.template import relative
    from wooedtw.study.animate import uiprmd_positions

    kw = {"signal": SegmentSignal(angle="Right shoulder", component="X", direction="rise",
                                  side="either")} if movement == "m07" else {}
    joints = ("Pelvis", "Head", "Thorax", "Right shoulder", "Right femur")
    ds = read_uiprmd(UIPRMD, UIPRMDOptions(movement=movement, joints=joints, **kw))
    k = joints.index(joint)
    words = motion_words(ds.mirror(), AXES_UIPRMD)[k]
    named = words.index(motion)

    def at(pos, *names):
        return pos[:, [M.index(n) for n in names]].mean(axis=1)

    best = []
    for r in ds.recordings[::6]:
        pos = uiprmd_positions(UIPRMD, r, ds.joint_names)
        lat = at(pos, "LASI") - at(pos, "RASI")
        lat[:, 2] = 0
        lat /= np.linalg.norm(lat, axis=1, keepdims=True)
        fwd = np.cross(lat, [0.0, 0.0, 1.0])

        plane, (tip, base) = {  # which marker vector, in which plane
            "Head": (lat, (("LFHD", "LBHD"), ("RFHD", "RBHD"))),
            "Right shoulder": (lat, (("RELB",), ("RSHO",))),
            "Right femur": (fwd, (("RKNE",), ("RASI", "RPSI"))),
        }[joint]
        v = at(pos, *tip) - at(pos, *base)
        signal = np.degrees(np.arctan2((v * plane).sum(1), v[:, 2]))
        if np.std(signal) < 2:  # the motion not done in this recording
            continue
        q = relative(rest_pose(r.rotations[:30]), r.rotations)[:, k]
        rv = from_wxyz(q).as_rotvec()
        best.append(int(np.argmax([abs(np.corrcoef(signal, rv[:, c])[0, 1])
                                   for c in range(3)])))
    assert len(best) >= 1
    assert np.mean(np.array(best) == named) >= 0.5, (words, best)


def test_the_assessment_template_keeps_the_data_sets_reflection_without_mirror():
    """Feedback words need the source's conventions whether or not mirroring is on."""
    from wooedtw.study.assessment import _template
    from wooedtw.study.layout import FoldWeights

    ds = synth.generate(synth.SquatConfig(n_subjects=2, n_recordings=4, seed=1))
    w = FoldWeights(np.ones(len(JOINTS)), tuple(JOINTS), "plw")
    for mirror in (False, True):
        t = _template(ds, ds.recordings[0].id, w, mirror, "squat")
        assert t.mirror_rule() == ds.reflection
