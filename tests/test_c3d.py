"""C3D files in: small files written with the c3d package's own writer."""

import c3d
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wooedtw.cli import main as cli
from wooedtw.data.readers.c3d import read_c3d, read_c3d_folder
from wooedtw.data.recording import load
from wooedtw.data.segmenting import SegmentSignal
from wooedtw.data.sides import to_one_side

MARKERS = ("LASI", "RASI", "LPSI", "RPSI", "LKNE", "RKNE", "LANK", "RANK")
ANGLES = ("PelvisAngles", "LHipAngles", "RHipAngles", "LKneeAngles", "RKneeAngles")


def _leg_raise(left: bool, n: int = 200, rng=None) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, P, 3) of a leg raise: standing, the ankle up 400 mm, down, standing;
    hip and knee flex with it (Plug-in Gait angles, the raised side's)."""
    rng = rng or np.random.default_rng(0)
    t = np.arange(n)
    up = np.clip((t - 50) / 30, 0, 1) * np.clip((170 - t) / 30, 0, 1)
    pts = np.zeros((n, len(MARKERS) + len(ANGLES), 3))
    base = {"LASI": (-120, 80, 950), "RASI": (120, 80, 950), "LPSI": (-50, -80, 960),
            "RPSI": (50, -80, 960), "LKNE": (-100, 0, 500), "RKNE": (100, 0, 500),
            "LANK": (-90, 0, 80), "RANK": (90, 0, 80)}
    for k, m in enumerate(MARKERS):
        pts[:, k] = base[m]
    raised = "L" if left else "R"
    pts[:, MARKERS.index(f"{raised}ANK"), 2] += 400 * up
    pts[:, MARKERS.index(f"{raised}KNE"), 1] += 200 * up
    a = len(MARKERS)
    pts[:, a + ANGLES.index(f"{raised}HipAngles"), 0] = 60 * up
    pts[:, a + ANGLES.index(f"{raised}KneeAngles"), 0] = 30 * up
    return pts + rng.normal(0, 0.3, pts.shape), rng.normal(0, 1, (n * 2, 2))


def _write(path, points, analog, units="mm", scale=1.0, lost=()):
    w = c3d.Writer(point_rate=100.0, analog_rate=200.0, point_scale=-1.0)
    frames = []
    for i in range(len(points)):
        p = np.zeros((points.shape[1], 5))
        p[:, :3] = points[i] * scale
        for k, (a, b) in lost:
            if a <= i < b:
                p[k, 3] = -1.0  # invalid sample
        frames.append((p, analog[2 * i: 2 * i + 2].T))
    w.add_frames(frames)
    w.set_point_labels(list(MARKERS + ANGLES))
    w.set_analog_labels(["Fz", "EMG1"])
    if units != "mm":
        w.get("POINT").set_str("UNITS", "point units", units)
    with open(path, "wb") as fh:
        w.write(fh)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("c3d")
    rng = np.random.default_rng(1)
    for s in range(1, 5):
        (root / f"s{s}").mkdir()
        for e in (1, 2):
            pts, an = _leg_raise(left=s == 3, rng=rng)
            _write(root / f"s{s}" / f"raise_{e}.c3d", pts, an,
                   lost=[(MARKERS.index("LKNE"), (100, 104))] if e == 2 else ())
    return root


def test_a_file_reads_back_points_angles_and_analog(tmp_path):
    pts, an = _leg_raise(left=False)
    _write(tmp_path / "a.c3d", pts, an, lost=[(0, (10, 12))])
    f = read_c3d(tmp_path / "a.c3d")
    assert f.rate == 100.0 and f.analog_rate == 200.0
    assert f.markers == MARKERS and f.angles == ANGLES
    np.testing.assert_allclose(f.table(["RANK"])[:, 0], pts[:, MARKERS.index("RANK")],
                               atol=1e-3)
    assert np.isnan(f.points[10:12, 0]).all() and np.isfinite(f.points[12, 0]).all()
    assert f.analog_labels == ("Fz", "EMG1") and f.analog.shape == (400, 2)
    np.testing.assert_allclose(f.analog, an, atol=1e-4)


def test_metres_are_read_as_millimetres(tmp_path):
    pts, an = _leg_raise(left=False)
    _write(tmp_path / "m.c3d", pts, an, units="m", scale=1e-3)
    f = read_c3d(tmp_path / "m.c3d")
    np.testing.assert_allclose(f.table(["RANK"])[:, 0], pts[:, MARKERS.index("RANK")],
                               atol=1e-2)


def test_a_folder_becomes_a_data_set_with_either_side_and_plugin_gait_mirroring(folder):
    sig = SegmentSignal(markers=("RANK",), axis="z", direction="rise", side="either")
    ds = read_c3d_folder(folder, "raise", ("standing", "raising", "raised", "lowering",
                                           "standing again"), sig)
    assert len(ds) == 8 and ds.subjects == ["s1", "s2", "s3", "s4"]
    assert ds.joint_names == ANGLES
    for r in ds:
        assert r.signal_label == f"{'L' if r.subject == 's3' else 'R'}ANK z (mm)"
        starts = np.flatnonzero(np.diff(r.segments)) + 1
        assert len(starts) == 4 and 45 <= starts[0] <= 60 and 160 <= starts[-1] <= 205
    refl = ds.mirror()
    assert refl.source.startswith("stated: Plug-in Gait")
    assert dict(zip(refl.joint_names, refl.axes, strict=True)) == {
        "PelvisAngles": "y", "LHipAngles": "none", "RHipAngles": "none",
        "LKneeAngles": "none", "RKneeAngles": "none"}
    one, table = to_one_side(ds)
    assert set(table.loc[table.mirrored, "subject"]) == {"s3"}
    # mirrored, the left raise is a right raise: its right hip now flexes
    hip = ds.joint_names.index("RHipAngles")
    for r in one:
        q = r.rotations[:, hip]
        assert np.degrees(2 * np.arccos(np.clip(np.abs(q[:, 0]), 0, 1))).max() > 50


def test_marker_only_files_align_on_markers_as_vectors(folder):
    sig = SegmentSignal(markers=("RANK",), axis="z", direction="rise", side="either")
    ds = read_c3d_folder(folder, "raise", tuple("abcde"), sig, joints=(), vectors=(
        "LANK", "RANK", "LKNE", "RKNE"), origin=("LASI", "RASI", "LPSI", "RPSI"))
    assert [c.kind for c in ds.channels][-4:] == ["vector"] * 4
    assert ds.recordings[1].missing is None or not ds.recordings[1].missing.all()


def test_bad_files_are_one_line_errors(tmp_path, folder):
    (tmp_path / "x.c3d").write_bytes(b"not a c3d file at all" * 20)
    with pytest.raises(ValueError, match="x.c3d: not a readable C3D file"):
        read_c3d(tmp_path / "x.c3d")
    with pytest.raises(ValueError, match="x.c3d: not a folder"):
        read_c3d_folder(tmp_path / "x.c3d", "a", tuple("abcde"),
                        SegmentSignal(markers=("RANK",)))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="empty: no .c3d files"):
        read_c3d_folder(tmp_path / "empty", "a", tuple("abcde"),
                        SegmentSignal(markers=("RANK",)))
    with pytest.raises(ValueError, match="signal: unknown marker 'RTOE'"):
        read_c3d_folder(folder, "a", tuple("abcde"), SegmentSignal(markers=("RTOE",)))


def test_the_cli_ingests_a_c3d_folder(folder, tmp_path):
    out = tmp_path / "ds"
    assert cli(["ingest", "--format", "c3d", str(folder), str(out), "--action", "raise",
                "--signal", 'markers=["RANK"]', "--signal", "direction=rise", "--signal",
                "side=either", "--one-side"]) == 0
    ds = load(out)
    assert len(ds) == 8 and {r.subject for r in ds if r.mirrored} == {"s3"}
    assert ds.reflection.source.startswith("stated: Plug-in Gait")


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_a_cut_or_mutated_file_is_refused_with_its_name_or_read(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("bad")
    pts, an = _leg_raise(left=False, n=30)
    _write(tmp / "ok.c3d", pts, an)
    raw = bytearray((tmp / "ok.c3d").read_bytes())
    if data.draw(st.booleans()):
        raw = raw[: data.draw(st.integers(0, len(raw) - 1))]
    else:
        for _ in range(data.draw(st.integers(1, 8))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
    (tmp / "bad.c3d").write_bytes(bytes(raw))
    try:
        f = read_c3d(tmp / "bad.c3d")
    except ValueError as exc:
        assert str(exc).startswith(str(tmp / "bad.c3d")) and "\n" not in str(exc)
    else:
        assert f.points.ndim == 3 and f.points.shape[2] == 3


def test_a_c3d_action_by_configuration(folder, tmp_path):
    from wooedtw.study.config import check_config
    from wooedtw.study.sources import make_dataset

    action = {"name": "raise", "source": "c3d", "path": str(folder), "one_side": True,
              "segments": ["standing", "raising", "raised", "lowering", "standing again"],
              "signal": {"markers": ["RANK"], "direction": "rise", "side": "either"}}
    check_config({"actions": [action]})
    ds = make_dataset(action, tmp_path / "ds")
    assert len(load(tmp_path / "ds")) == 8 and {r.subject for r in ds if r.mirrored} == {"s3"}
    with pytest.raises(ValueError, match="actions.raise: signal.direction"):
        check_config({"actions": [action | {"signal": {"markers": ["RANK"],
                                                       "direction": "up"}}]})


def test_info_lists_what_moves_in_a_c3d_folder(folder, capsys):
    from wooedtw.data.readers.c3d import what_moves

    table = what_moves(folder)
    markers = table[table.kind == "marker"]
    assert set(markers.head(2).name) == {"RANK", "LANK"}  # one subject raises the left
    top = markers.iloc[0]
    assert top["name"] == "RANK" and top.side == "right" and top.range_p90 > 350
    angles = table[table.kind == "angle"]
    assert angles.iloc[0]["name"] in ("RHipAngles", "LHipAngles")
    assert cli(["info", str(folder), "--moves", "--top", "2"]) == 0
    assert "RANK" in capsys.readouterr().out


def test_a_whole_trial_and_its_annotations_become_executions(tmp_path):
    """One C3D trial of three leg raises (right, left, right) and an annotation table in
    frames: three executions, their segments from each one's ankle height (either side),
    and the session; the same trial's what-moves table through the one reader."""
    from wooedtw.data.readers import what_moves
    from wooedtw.data.sessions import load_session

    rng = np.random.default_rng(5)
    parts = [_leg_raise(left=side, rng=rng) for side in (False, True, False)]
    pts = np.concatenate([p for p, _ in parts])
    analog = np.concatenate([a for _, a in parts])
    (tmp_path / "trials").mkdir()
    _write(tmp_path / "trials" / "s9_session.c3d", pts, analog)
    (tmp_path / "ann.csv").write_text("start,end,label\n20,200,raise\n220,400,raise\n"
                                      "420,600,raise\n")
    (tmp_path / "sig.yaml").write_text("raise: {markers: [RANK], axis: z, direction: rise, "
                                       "side: either}\n")
    out = tmp_path / "in"
    assert cli(["ingest", "--format", "c3d", str(tmp_path / "trials"), str(out),
                "--annotations", str(tmp_path / "ann.csv"), "--signals",
                str(tmp_path / "sig.yaml")]) == 0
    ds = load(out / "executions" / "raise")
    assert len(ds) == 3 and set(ds.subjects) == {"s9"}
    assert all(r.source.endswith("segments: signal") for r in ds)
    truth = load_session(out / "sessions" / "s9_session").intervals()
    assert truth["first"].tolist() == [20, 220, 420] and truth["last"].tolist() == [
        199, 399, 599]
    table = what_moves("c3d", tmp_path / "trials")
    top = table[table.kind == "marker"].iloc[0]
    assert top["name"] in ("LANK", "RANK") and top.component == "z"


def test_the_units_option_applies_where_a_file_says_none(tmp_path, monkeypatch):
    """`--units` (ReadOptions.units) for files without POINT:UNITS; a file's own unit
    wins where it has one."""
    import wooedtw.data.readers.c3d as reader_c3d
    from wooedtw.data.readers import ReadOptions, reader

    pts, an = _leg_raise(left=False)
    (tmp_path / "f").mkdir()
    _write(tmp_path / "f" / "a.c3d", pts, an)
    said = reader("c3d").takes(tmp_path / "f", ReadOptions(units="cm"))[0]
    plain = read_c3d(tmp_path / "f" / "a.c3d")
    np.testing.assert_allclose(said.positions, plain.table(plain.markers))  # file: mm
    own = reader_c3d._param_strings
    monkeypatch.setattr(reader_c3d, "_param_strings",
                        lambda r, g, n: () if n == "UNITS" else own(r, g, n))
    cm = reader("c3d").takes(tmp_path / "f", ReadOptions(units="cm"))[0]
    np.testing.assert_allclose(cm.positions, 10 * plain.table(plain.markers), rtol=1e-6)
