"""ASF/AMC in: a small CMU-style skeleton and motions the tests write."""

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from wooedtw.cli import main as cli
from wooedtw.data.readers import reader
from wooedtw.data.readers.acclaim import forward, motion, read_acclaim_folder, read_amc, read_asf
from wooedtw.data.recording import load
from wooedtw.data.rotations import from_wxyz
from wooedtw.data.segmenting import SegmentSignal
from wooedtw.data.sides import to_one_side

ASF = """# a CMU-style skeleton: x to the subject's left, y up
:version 1.10
:name VICON
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
  test skeleton
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name lhipjoint
     direction 1 0 0
     length 4.5
     axis 0 0 0  XYZ
  end
  begin
     id 2
     name lfemur
     direction 0 -1 0
     length 9
     axis 0 0 20  XYZ
    dof rx ry rz
    limits (-160.0 20.0) (-70.0 70.0) (-60.0 70.0)
  end
  begin
     id 3
     name ltibia
     direction 0 -1 0
     length 9
     axis 0 0 20  XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 4
     name rhipjoint
     direction -1 0 0
     length 4.5
     axis 0 0 0  XYZ
  end
  begin
     id 5
     name rfemur
     direction 0 -1 0
     length 9
     axis 0 0 -20  XYZ
    dof rx ry rz
    limits (-160.0 20.0) (-70.0 70.0) (-70.0 60.0)
  end
  begin
     id 6
     name rtibia
     direction 0 -1 0
     length 9
     axis 0 0 -20  XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 7
     name lowerback
     direction 0 1 0
     length 9
     axis 0 0 0  XYZ
    dof rx ry rz
  end
:hierarchy
  begin
    root lhipjoint rhipjoint lowerback
    lhipjoint lfemur
    lfemur ltibia
    rhipjoint rfemur
    rfemur rtibia
  end
"""


def _amc(frames) -> str:
    """AMC text of frames: dicts bone -> values."""
    out = ["#!OML:ASF test.asf", ":FULLY-SPECIFIED", ":DEGREES"]
    for i, f in enumerate(frames, start=1):
        out.append(str(i))
        out += [f"{b} {' '.join(f'{v:.4f}' for v in vals)}" for b, vals in f.items()]
    return "\n".join(out) + "\n"


def _raise(side: str, n=150, twist=10.0):
    """A leg raise: the hip flexes 80 degrees (rx negative lifts the thigh forward in
    CMU's frames) and turns `twist` degrees about the thigh, the knee follows; with the
    left leg, the mirror image by construction (the axes' z turns are mirror images)."""
    t = np.arange(n)
    up = np.clip((t - 40) / 25, 0, 1) * np.clip((120 - t) / 25, 0, 1)
    frames = []
    for u in up:
        f = {"root": [0, 17, 0, 0, 0, 0], "lfemur": [0, 0, 0], "ltibia": [0],
             "rfemur": [0, 0, 0], "rtibia": [0], "lowerback": [0, 0, 0]}
        sign = 1 if side == "r" else -1  # the left raise mirrors y and z turns
        f[f"{side}femur"] = [-80 * u, sign * twist * u, sign * 5 * u]
        f[f"{side}tibia"] = [40 * u]
        frames.append(f)
    return _amc(frames)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("cmu")
    for s, side in ((86, "r"), (87, "l"), (88, "r")):
        (root / f"{s}.asf").write_text(ASF)
        for e in (1, 2):
            (root / f"{s}_{e:02d}.amc").write_text(_raise(side))
    return root


def test_forward_kinematics_of_the_rest_pose_and_a_flexion(folder):
    sk = read_asf(folder / "86.asf")
    assert sk.names == ("root", "lhipjoint", "lfemur", "ltibia", "rhipjoint", "rfemur",
                        "rtibia", "lowerback")
    assert sk.mm_per_unit == pytest.approx(25.4 / 0.45)
    values = read_amc(folder / "86_01.amc", sk)
    q, pos = motion(sk, values)
    unit = 25.4 / 0.45
    root = np.array([0, 17, 0]) * unit
    # standing: the right ankle 4.5 units to the right and 18 below the root
    np.testing.assert_allclose(pos[0, sk.names.index("rtibia")], root + [-4.5 * unit,
                                                                          -18 * unit, 0],
                               atol=1e-6)
    # at the top of the raise the right knee is forward (+z) and up; the left stays
    top = 80
    knee = pos[top, sk.names.index("rfemur")] - pos[top, sk.names.index("rhipjoint")]
    assert knee[2] > 0.9 * 9 * unit * np.sin(np.radians(70)) and knee[1] > -0.3 * 9 * unit
    np.testing.assert_allclose(pos[top, sk.names.index("ltibia")],
                               pos[0, sk.names.index("ltibia")], atol=1e-6)
    # the bone rotation is C M C^-1 with the dofs applied x, y, z
    c = Rotation.from_euler("xyz", [0, 0, -20], degrees=True)
    m = Rotation.from_euler("xyz", values["rfemur"][top], degrees=True)
    got = from_wxyz(q[top, sk.names.index("rfemur")])
    assert (got.inv() * (c * m * c.inv())).magnitude() < 1e-9


def test_mirroring_an_acclaim_motion_mirrors_its_positions(folder):
    """The left raise, mirrored by the stated reflection (every joint's x axis: CMU's
    world-aligned bone frames), has the right raise's rotations, and forward kinematics of
    any mirrored pose is the x-reflected pose."""
    ds = read_acclaim_folder(folder, "raise", tuple("abcde"),
                             SegmentSignal(markers=("rtibia",), axis="y", direction="rise",
                                           side="either"))
    assert len(ds) == 6 and ds.subjects == ["86", "87", "88"]
    assert ds.joint_names[0] == "root"
    left = [r for r in ds if r.subject == "87"]
    assert all(r.signal_label == "ltibia y (mm)" for r in left)
    refl = ds.mirror()
    assert set(refl.axes) == {"x"} and refl.vertical == "y"
    right = ds["86_01"].rotations
    np.testing.assert_allclose(np.abs(np.einsum("tkc,tkc->tk", refl.apply(left[0].rotations),
                                                right)), 1, atol=1e-9)
    one, table = to_one_side(ds)
    assert set(table.loc[table.mirrored, "subject"]) == {"87"}
    sk = read_asf(folder / "86.asf")
    rng = np.random.default_rng(3)
    values = {"root": np.zeros((5, 6))} | {
        b.name: rng.uniform(-60, 60, (5, len(b.dof))) for b in sk.bones}
    q, pos = motion(sk, values)
    mirrored = forward(sk, refl.apply(q), pos[:, 0] * [-1, 1, 1])
    np.testing.assert_allclose(mirrored, pos[:, refl.order()] * [-1, 1, 1], atol=1e-6)


def test_bad_files_name_file_and_line(tmp_path, folder):
    (tmp_path / "a.asf").write_text(ASF.replace("length 9\n     axis 0 0 20  XYZ\n    dof rx\n",
                                                "length nine\n     axis 0 0 20  XYZ\n"
                                                "    dof rx\n", 1))
    with pytest.raises(ValueError, match=r"a.asf: line \d+: expected 1 number,"):
        read_asf(tmp_path / "a.asf")
    sk = read_asf(folder / "86.asf")
    (tmp_path / "b.amc").write_text(":DEGREES\n1\nroot 0 0 0 0 0 0\nrfemur 1 2\n")
    with pytest.raises(ValueError, match=r"b.amc: line 4: rfemur has 2 values, its degrees "
                                         "of freedom are 3"):
        read_amc(tmp_path / "b.amc", sk)
    (tmp_path / "c.amc").write_text("1\nrknee 1 2 3\n")
    with pytest.raises(ValueError, match=r"c.amc: line 2: bone 'rknee' is not in 86.asf"):
        read_amc(tmp_path / "c.amc", sk)
    (tmp_path / "d.asf").write_text(ASF.replace("    rfemur rtibia\n", ""))
    with pytest.raises(ValueError, match=r"d.asf: bones \['rtibia'\] are not reached"):
        read_asf(tmp_path / "d.asf")


def test_the_cli_ingests_an_acclaim_folder(folder, tmp_path):
    out = tmp_path / "ds"
    assert cli(["ingest", "--format", "asf-amc", str(folder), str(out), "--action", "raise",
                "--signal", 'markers=["rtibia"]', "--signal", "axis=y", "--signal",
                "direction=rise", "--signal", "side=either", "--frame-rate", "120"]) == 0
    assert len(load(out)) == 6


def test_an_acclaim_action_by_configuration(folder, tmp_path):
    from wooedtw.study.sources import make_dataset

    ds = make_dataset({"name": "raise", "source": "asf-amc", "path": str(folder),
                       "segments": list("abcde"), "one_side": True,
                       "signal": {"markers": ["rtibia"], "axis": "y", "direction": "rise",
                                  "side": "either"}}, tmp_path / "ds")
    assert len(ds) == 6 and {r.subject for r in ds if r.mirrored} == {"87"}
    assert load(tmp_path / "ds").reflection == ds.reflection


def _session_amc(sides=("r", "l", "r"), n=150) -> str:
    """One AMC of leg raises done one after another (each `n` frames, rest between)."""
    frames = []
    for side in sides:
        text = _raise(side, n)
        frames += [line for line in text.splitlines()[3:]]
    out, k = ["#!OML:ASF test.asf", ":FULLY-SPECIFIED", ":DEGREES"], 0
    for line in frames:  # renumber the frames 1..N
        if line.strip().isdigit():
            k += 1
            line = str(k)
        out.append(line)
    return "\n".join(out) + "\n"


def test_a_whole_take_and_its_annotations_become_executions_and_a_session(tmp_path, capsys):
    """An AMC session (raises of alternating legs, no cutting by hand) with an annotation
    table in seconds: three executions with their sides, and the session's truth; the
    repetitions inside one labelled segment found by each knee's height; what moves in
    the folder without naming its format."""
    from wooedtw.data.sessions import load_session

    (tmp_path / "cmu").mkdir()
    (tmp_path / "cmu" / "86.asf").write_text(ASF)
    (tmp_path / "cmu" / "86_07.amc").write_text(_session_amc())
    (tmp_path / "ann.csv").write_text("recording,start_s,end_s,label,side\n"
                                      "86_07,0.25,1.1,raise,right\n"
                                      "86_07,1.5,2.35,raise,left\n"
                                      "86_07,2.75,3.6,raise,right\n")
    (tmp_path / "sig.yaml").write_text("raise: {markers: [rtibia], axis: y, direction: rise, "
                                       "side: either}\n")
    out = tmp_path / "in"
    assert cli(["ingest", "--format", "asf-amc", str(tmp_path / "cmu"), str(out),
                "--annotations", str(tmp_path / "ann.csv"), "--signals",
                str(tmp_path / "sig.yaml")]) == 0
    ds = load(out / "executions" / "raise")
    assert [r.id for r in ds] == ["86_07_000", "86_07_001", "86_07_002"]
    assert [r.side for r in ds] == ["right", "left", "right"] and set(ds.subjects) == {"86"}
    assert all(r.source.endswith("segments: signal") for r in ds)
    truth = load_session(out / "sessions" / "86_07").intervals()
    assert truth["first"].tolist() == [30, 180, 330]  # 0.25 s, 1.5 s, 2.75 s at 120 fps
    (tmp_path / "seg.csv").write_text("recording,start,end,label\n86_07,0,450,raise\n")
    assert cli(["repetitions", "--format", "asf-amc", str(tmp_path / "cmu"),
                str(tmp_path / "seg.csv"), str(tmp_path / "reps.csv"), "--signals",
                str(tmp_path / "sig.yaml")]) == 0
    reps = pd.read_csv(tmp_path / "reps.csv")
    assert reps.side.tolist() == ["right", "left", "right"]
    # each raise leaves rest at frame 40 of its 150 and is back by 120: 10 % of the way
    starts = reps.start.to_numpy() - [0, 150, 300]
    ends = reps.end.to_numpy() - [0, 150, 300]
    assert ((40 <= starts) & (starts <= 55)).all() and ((105 <= ends) & (ends <= 121)).all()
    capsys.readouterr()
    assert cli(["info", str(tmp_path / "cmu"), "--moves", "--top", "3"]) == 0
    assert "rtibia" in capsys.readouterr().out


def test_a_folder_with_two_subjects_finds_each_ones_skeleton(tmp_path):
    """CMU-style names and other names: each AMC finds the ASF its name starts with."""
    (tmp_path / "13.asf").write_text(ASF)
    (tmp_path / "subject86.asf").write_text(ASF)
    (tmp_path / "13_29.amc").write_text(_raise("r"))
    (tmp_path / "subject86_walk.amc").write_text(_raise("l"))
    takes = reader("asf-amc").takes(tmp_path)
    assert [(t.id, t.subject) for t in takes] == [("13_29", "13"),
                                                 ("subject86_walk", "subject86")]


@pytest.mark.parametrize("line, message", [
    ("rtibia 0 99 99", r"line 4: rtibia has 3 values, its degrees of freedom are 1"),
    ("rtibia nan", r"line 4: rtibia 'nan' is not 1 finite number of a pose"),
    ("rtibia 1e400", r"line 4: rtibia '1e400' is not 1 finite number"),
    ("rtibia true", r"line 4: rtibia expected 1 number, got 'true'"),
    ("root 0 0 0 0 0 0", r"line 4: bone 'root' twice in one frame")])
def test_an_amc_line_is_read_whole_or_refused(tmp_path, folder, line, message):
    """A bone line with more values than its degrees of freedom (they were dropped), or
    with a value that is not a finite number (NaN became 'zero norm quaternions')."""
    sk = read_asf(folder / "86.asf")
    (tmp_path / "x.amc").write_text(f":DEGREES\n1\nroot 0 0 0 0 0 0\n{line}\n")
    with pytest.raises(ValueError, match=message):
        read_amc(tmp_path / "x.amc", sk)


@pytest.mark.parametrize("old, new, message", [
    ("  length 0.45", "  length 0", r"length unit 0 is not positive"),
    ("  angle deg", "  angle", r"'angle' has no value"),
    ("  angle deg", "  angle grad", r"angle unit 'grad' is neither deg nor rad"),
    ("    name lfemur", "    name", r"'name' has no value"),
    ("    dof rx ry rz", "    dof r", r"degrees of freedom 'r': each once"),
    ("XYZ", "XYQ", r"axis order 'XYQ' is not a permutation of XYZ"),
    ("length 9", "length -9", r"bone length -9 is negative")])
def test_a_malformed_asf_line_is_named(tmp_path, old, new, message):
    assert old in ASF
    (tmp_path / "m.asf").write_text(ASF.replace(old, new, 1))
    with pytest.raises(ValueError, match=r"m.asf: line \d+: " + message):
        read_asf(tmp_path / "m.asf")


def test_one_skeleton_for_several_peoples_files_keeps_them_apart(tmp_path):
    """One ASF in a folder of two people's AMC files: each file's subject is its own
    name's (before, every file became the ASF's subject: two people merged)."""
    (tmp_path / "shared.asf").write_text(ASF)
    (tmp_path / "ann_walk.amc").write_text(_raise("r"))
    (tmp_path / "ben_walk.amc").write_text(_raise("l"))
    assert [t.subject for t in reader("asf-amc").takes(tmp_path)] == ["ann", "ben"]
    ds = read_acclaim_folder(tmp_path, "raise", list("abcde"), SegmentSignal(
        markers=("rtibia",), axis="y", direction="rise", side="either"))
    assert ds.subjects == ["ann", "ben"]
