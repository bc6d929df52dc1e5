import gzip
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import UIPRMD, needs_uiprmd
from scipy.spatial.transform import Rotation

import wooedtw
from wooedtw.cli import main as cli
from wooedtw.data import synth
from wooedtw.data.readers import bvh, uiprmd
from wooedtw.data.readers import table as table_reader
from wooedtw.data.recording import Dataset, Recording, load, save, segments_from_starts
from wooedtw.data.rotations import fill_gaps, to_wxyz
from wooedtw.study.folds import check_folds, make_folds

SMALL = synth.SquatConfig(n_subjects=6, n_recordings=10)


@pytest.fixture(scope="module")
def small():
    return synth.generate(SMALL)


def test_synth_default_scale_and_determinism():
    ds = synth.generate()
    assert len(ds) == 95 and len(ds.subjects) == 49
    assert len(ds.joint_names) == 19
    assert {r.frame_rate for r in ds} == {120.0}
    again = synth.generate()
    for a, b in zip(ds, again, strict=True):
        np.testing.assert_array_equal(a.rotations, b.rotations)
        np.testing.assert_array_equal(a.segments, b.segments)
    other = synth.generate(synth.SquatConfig(seed=5))
    assert not np.array_equal(other.recordings[0].rotations, ds.recordings[0].rotations)
    frames = np.median([r.n_frames for r in ds])
    assert 400 < frames < 650  # the paper: about 500 frames at 120 Hz


def test_synth_segments_truth_and_units(small):
    for r in small:
        assert (np.diff(r.segments) >= 0).all()
        assert set(r.segments) == set(range(5))
        assert (np.diff(r.truth) >= -1e-12).all() and 0 <= r.truth.min() < r.truth.max() <= 1
        np.testing.assert_allclose(np.linalg.norm(r.rotations, axis=-1), 1, atol=1e-9)
        np.testing.assert_allclose(r.rotations[0, 0], [1, 0, 0, 0], atol=1e-9)  # root


def test_synth_raw_output_has_capture_artefacts():
    cfg = synth.SquatConfig(n_subjects=8, n_recordings=8, gap_probability=1.0,
                            sign_flip_probability=1.0)
    raw = list(synth.generate_raw(cfg))
    assert all(np.isnan(q).any() for _, _, q, _, _ in raw)
    # sign flips: consecutive quaternions of a joint pointing to opposite hemispheres
    q = raw[0][2]
    dots = np.einsum("tkc,tkc->tk", q[1:], q[:-1])
    assert (dots < -0.5).any()


def test_synth_rejects_bad_settings():
    with pytest.raises(ValueError, match="synth.seed: must be a non-zero"):
        synth.SquatConfig.from_dict({"seed": 0})
    with pytest.raises(ValueError, match="synth.nope: unknown setting"):
        synth.SquatConfig.from_dict({"nope": 1})
    with pytest.raises(ValueError, match="synth.n_recordings"):
        synth.SquatConfig.from_dict({"n_subjects": 5, "n_recordings": 3})
    with pytest.raises(ValueError, match=r"synth.down_s: expected \[low, high\]"):
        synth.SquatConfig.from_dict({"down_s": [2.0, 1.0]})


def test_save_load_roundtrip_is_atomic(tmp_path, small):
    out = save(small, tmp_path / "ds")
    back = load(out)
    assert back.joint_names == small.joint_names
    assert back.segment_names == small.segment_names
    for a, b in zip(small, back, strict=True):
        assert (a.id, a.subject, a.frame_rate) == (b.id, b.subject, b.frame_rate)
        np.testing.assert_array_equal(a.rotations, b.rotations)
        np.testing.assert_array_equal(a.segments, b.segments)
        np.testing.assert_array_equal(a.truth, b.truth)
    save(small.subset([small.recordings[0].id]), out)  # replacing leaves no debris
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]
    assert len(load(out)) == 1


def test_load_names_file_and_problem(tmp_path, small):
    out = save(small, tmp_path / "ds")
    with pytest.raises(ValueError, match="dataset.json: missing"):
        load(tmp_path)
    rec = out / "recordings" / f"{small.recordings[1].id}.npz"
    rec.unlink()
    with pytest.raises(ValueError, match=rf"{rec.name}: missing \(listed in manifest.csv\)"):
        load(out)
    meta = out / "dataset.json"
    meta.write_text(meta.read_text().replace('"version": 1', '"version": 9'))
    with pytest.raises(ValueError, match="version 9, this reads 1"):
        load(out)


def test_dataset_validation_names_the_recording(small):
    r = small.recordings[0]
    bad = Recording("x", r.rotations[:, :3], r.segments, "s", 120.0)
    with pytest.raises(ValueError, match="recording 'x': rotations have shape"):
        Dataset("squat", small.joint_names, small.segment_names, (bad,))
    bad = Recording("y", r.rotations, r.segments + 7, "s", 120.0)
    with pytest.raises(ValueError, match="recording 'y': segment index outside"):
        Dataset("squat", small.joint_names, small.segment_names, (bad,))


def test_segments_from_starts():
    np.testing.assert_array_equal(segments_from_starts([0, 2, 3], 5, "f"), [0, 0, 1, 2, 2])
    with pytest.raises(ValueError, match="f: segment starts out of order"):
        segments_from_starts([0, 3, 2], 5, "f")
    with pytest.raises(ValueError, match="f: segment start 5 is past the end"):
        segments_from_starts([0, 5], 5, "f")
    with pytest.raises(ValueError, match="f: the first segment must start at frame 0"):
        segments_from_starts([1, 3], 5, "f")


def test_fill_gaps_interpolates_along_the_great_circle():
    angles = np.linspace(0, 90, 11)
    q = to_wxyz(Rotation.from_euler("x", angles[:, None], degrees=True))[:, None, :]
    holed = q.copy()
    holed[3:7] = np.nan
    filled, count = fill_gaps(holed, 5, "rec")
    assert count == 4
    np.testing.assert_allclose(filled, q, atol=1e-12)
    with pytest.raises(ValueError, match=r"rec: joint 0 misses frames 3-6 \(4 > max_gap 3\)"):
        fill_gaps(holed, 3, "rec")
    holed[0] = np.nan
    with pytest.raises(ValueError, match="rec: joint 0 has 1 missing frames at the start"):
        fill_gaps(holed, 5, "rec")


def test_folds_keep_subjects_apart(small):
    table = make_folds(small, 5, seed=3)
    check_folds(table, small)
    assert table.groupby("subject")["fold"].nunique().max() == 1
    assert sorted(table["fold"].unique()) == [0, 1, 2, 3, 4]
    pd.testing.assert_frame_equal(table, make_folds(small, 5, seed=3))
    with pytest.raises(ValueError, match="folds: 6 subjects cannot fill 7 folds"):
        make_folds(small, 7)


def test_folds_at_paper_scale():
    ds = synth.generate()
    table = make_folds(ds, 5, seed=1)
    counts = table["fold"].value_counts()
    assert counts.sum() == 95 and counts.max() - counts.min() <= 2
    assert table.groupby("subject")["fold"].nunique().max() == 1


def _write_bvh(path, rotations_deg, order="ZXY", frame_time=1 / 120):
    """A 3-joint chain with the given channel order; rotations_deg (T, 3, 3) in `order`."""
    ch = " ".join(f"{a}rotation" for a in order)
    lines = ["HIERARCHY", "ROOT Hips", "{", "  OFFSET 0 0 0",
             f"  CHANNELS 6 Xposition Yposition Zposition {ch}",
             "  JOINT Thigh", "  {", "    OFFSET 0 -1 0", f"    CHANNELS 3 {ch}",
             "    JOINT Shin", "    {", "      OFFSET 0 -1 0", f"      CHANNELS 3 {ch}",
             "      End Site", "      {", "        OFFSET 0 -1 0", "      }", "    }", "  }",
             "}", "MOTION", f"Frames: {len(rotations_deg)}", f"Frame Time: {frame_time}"]
    for frame in rotations_deg:
        vals = [0.0, 1.0, 0.0] + list(frame.reshape(-1))
        lines.append(" ".join(f"{v:.6f}" for v in vals))
    Path(path).write_text("\n".join(lines) + "\n")


def test_bvh_reads_known_rotations(tmp_path, rng):
    angles = rng.uniform(-60, 60, size=(20, 3, 3))
    _write_bvh(tmp_path / "p01_rep1.bvh", angles)
    q, rate, names = bvh.read_bvh(tmp_path / "p01_rep1.bvh",
                                     joint_map={"Hips": "hips", "Thigh": "thigh",
                                                "Shin": "shin"})
    assert names == ("hips", "thigh", "shin") and rate == pytest.approx(120)
    expect = to_wxyz(Rotation.from_euler("ZXY", angles.reshape(-1, 3), degrees=True))
    expect = expect.reshape(20, 3, 4)
    root = Rotation.from_euler("ZXY", angles[:, 0], degrees=True)
    expect[:, 0] = to_wxyz(root[0].inv() * root)
    np.testing.assert_allclose(np.abs(np.einsum("tkc,tkc->tk", q, expect)), 1, atol=1e-6)
    pd.DataFrame({"segment": ["a", "b", "c"], "start": [0, 5, 12]}).to_csv(
        tmp_path / "p01_rep1.segments.csv", index=False)
    ds = bvh.read_bvh_folder(tmp_path, "kick", ["a", "b", "c"])
    assert ds.recordings[0].subject == "p01"
    np.testing.assert_array_equal(np.bincount(ds.recordings[0].segments), [5, 7, 8])
    pd.DataFrame({"segment": ["a", "b", "c"], "start": [0, 12, 5]}).to_csv(
        tmp_path / "p01_rep1.segments.csv", index=False)
    with pytest.raises(ValueError, match="segments.csv: segment starts out of order"):
        bvh.read_bvh_folder(tmp_path, "kick", ["a", "b", "c"])
    pd.DataFrame({"segment": ["a", "b", "c"], "start": [0, 5, 40]}).to_csv(
        tmp_path / "p01_rep1.segments.csv", index=False)
    with pytest.raises(ValueError, match="segment start 40 is past the end"):
        bvh.read_bvh_folder(tmp_path, "kick", ["a", "b", "c"])
    with pytest.raises(ValueError, match="no joint 'knee'"):
        bvh.read_bvh(tmp_path / "p01_rep1.bvh", joints=["knee"])


def test_table_roundtrip(tmp_path, small):
    sub = small.subset([r.id for r in small.recordings[:3]])
    rows = []
    for r in sub:
        for t in range(r.n_frames):
            for k, j in enumerate(sub.joint_names):
                rows.append((r.id, r.subject, t, j, *r.rotations[t, k],
                             sub.segment_names[r.segments[t]]))
    table = pd.DataFrame(rows, columns=["recording", "subject", "frame", "joint", "w", "x",
                                        "y", "z", "segment"])
    table.loc[5 * 19 + 2, ["w", "x", "y", "z"]] = np.nan  # a one-frame gap
    table.to_csv(tmp_path / "q.csv", index=False)
    ds = table_reader.read_table(tmp_path / "q.csv", "squat", sub.segment_names, 120.0)
    for a, b in zip(sub, ds, strict=True):
        np.testing.assert_array_equal(a.segments, b.segments)
        assert np.abs(np.einsum("tkc,tkc->tk", a.rotations, b.rotations)).min() > 0.999
    table.loc[0, "segment"] = "jumping"
    table.to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(ValueError, match=r"unknown segments \['jumping'\]"):
        table_reader.read_table(tmp_path / "bad.csv", "squat", sub.segment_names, 120.0)


@needs_uiprmd
def test_uiprmd_deep_squats():
    ds = uiprmd.read_uiprmd(UIPRMD)
    assert len(ds) == 100 and len(ds.subjects) == 10
    assert ds.joint_names == uiprmd.UIPRMD_19
    for r in ds:
        assert (np.diff(r.segments) >= 0).all() and set(r.segments) == set(range(5))
    # knee flexion: the tibia triples turn far more than the pelvis
    tib = ds.joint_names.index("Left tibia")
    peak = [np.degrees(2 * np.arccos(np.clip(np.abs(r.rotations[:, tib] @ r.rotations[0, tib]),
                                             0, 1))).max() for r in ds]
    assert np.median(peak) > 90


@needs_uiprmd
@pytest.mark.parametrize("movement", ["m03", "m05"])
def test_uiprmd_other_movements(movement):
    ds = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement=movement))
    assert len(ds) >= 80 and len(ds.subjects) >= 9
    assert ds.action == uiprmd.UIPRMD_ACTIONS[movement]


def _broken_copy(tmp_path, edit):
    src = UIPRMD / "vicon"
    dst = tmp_path / "vicon"
    for sub in ("angles", "positions"):
        (dst / sub).mkdir(parents=True)
        for p in sorted((src / sub).glob("m01_s01_e0[12]_*")):
            shutil.copy(p, dst / sub / p.name)
    target = dst / "angles" / "m01_s01_e02_angles.txt.gz"
    edit(target)
    return tmp_path, target


@needs_uiprmd
@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda p: p.write_bytes(gzip.compress(b"1,2,3\n")), "row 1 has 3 values, expected 117"),
        (lambda p: p.write_bytes(gzip.compress((",".join(["1"] * 116 + ["abc"]) + "\n")
                                               .encode())), "'abc' is not a number"),
        (lambda p: p.write_bytes(p.read_bytes()[:200]), "unreadable"),
    ],
    ids=["columns", "number", "truncated"],
)
def test_uiprmd_errors_name_the_file(tmp_path, edit, message, capsys):
    folder, target = _broken_copy(tmp_path, edit)
    with pytest.raises(ValueError, match=message) as info:
        uiprmd.read_uiprmd(folder)
    assert target.name in str(info.value)
    code = cli(["ingest", "--format", "ui-prmd", str(folder), str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("error: ")
    assert not (tmp_path / "out").exists()  # nothing half-written


@needs_uiprmd
def test_uiprmd_unknown_joint():
    with pytest.raises(ValueError, match=r"joints: unknown UI-PRMD segment names \['Tail'\]"):
        uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(joints=("Pelvis", "Tail")))


def test_cli_commands(tmp_path, capsys):
    out = tmp_path / "squat"
    assert cli(["synth", str(out), "--set", "n_subjects=5", "--set", "n_recordings=7"]) == 0
    assert cli(["folds", str(out), str(tmp_path / "folds.csv")]) == 0
    folds = pd.read_csv(tmp_path / "folds.csv")
    assert len(folds) == 7 and folds.groupby("subject")["fold"].nunique().max() == 1
    assert cli(["info", str(out), "--ranges"]) == 0
    text = capsys.readouterr().out
    assert "recordings                               7" in text and "l_shin" in text
    assert cli(["info", str(tmp_path / "nothing")]) == 2
    assert "dataset.json: missing" in capsys.readouterr().err


def test_quality_ignores_sign_flips_in_data(small):
    r, ref = small.recordings[1], small.recordings[0]
    flipped = r.rotations * np.where(np.arange(r.n_frames) % 2, -1, 1)[:, None, None]
    a = wooedtw.align(r.rotations, ref.rotations, path_weighting=True)
    b = wooedtw.align(flipped, ref.rotations, path_weighting=True)
    np.testing.assert_array_equal(a.path, b.path)


@needs_uiprmd
def test_real_deep_squat_study_matches_its_baseline(tmp_path):
    """A reduced study on the real UI-PRMD deep squats (3 folds, 20 CMA-ES iterations,
    3 fractions) against its committed baseline: a change that degrades real-data
    alignment fails here. Renew on purpose with ``wooedtw regress --accept``."""
    from wooedtw.study.regress import check
    from wooedtw.study.runs import run_in_memory

    baseline = Path(__file__).parent / "baselines" / "uiprmd-m01-reduced.csv"
    ds = uiprmd.read_uiprmd(UIPRMD)
    _, summary = run_in_memory(ds, n_folds=3, seed=1, cma={"iterations": 20, "seed": 1},
                               fractions=[0.2, 0.6, 1.0])
    current = tmp_path / "summary.csv"
    summary.to_csv(current, index=False)
    passed, report = check(current, baseline, tolerance=0.01)
    assert passed, report


def test_a_bvh_take_comes_in_whole_with_its_annotations(tmp_path):
    """A BVH take of two kicks with an annotation table: two executions (the root's turn
    about the vertical taken out of the whole take), and a session."""
    from wooedtw.cli import main as cli
    from wooedtw.data.readers import reader
    from wooedtw.data.recording import load

    t = np.linspace(0, np.pi, 60)
    angles = np.zeros((200, 3, 3))
    angles[:, 0, 2] = 35.0  # the root faces 35 degrees off (Y, ZXY order): no matter
    for a in (20, 120):  # the thigh swings twice
        angles[a:a + 60, 1, 1] = 70 * np.sin(t) ** 2
    _write_bvh(tmp_path / "p02_kicks.bvh", angles)
    (take,) = reader("bvh").takes(tmp_path)
    assert take.id == "p02_kicks" and take.subject == "p02" and take.frame_rate == 120
    np.testing.assert_allclose(np.abs(take.frames[:, 0, 0]), 1.0, atol=1e-9)
    (tmp_path / "ann.csv").write_text("start,end,label\n15,85,kick\n115,185,kick\n")
    assert cli(["ingest", "--format", "bvh", str(tmp_path), str(tmp_path / "in"),
                "--annotations", str(tmp_path / "ann.csv")]) == 0
    ds = load(tmp_path / "in" / "executions" / "kick")
    assert [r.n_frames for r in ds] == [70, 70]
