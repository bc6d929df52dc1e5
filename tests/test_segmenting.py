"""Segment truth from a chosen signal: the event rule, the signals, the refusal on noise,
and the UI-PRMD reader in both folder layouts."""

import gzip
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import UIPRMD, needs_uiprmd

from wooedtw.cli import main as cli
from wooedtw.data import synth
from wooedtw.data.readers import uiprmd
from wooedtw.data.recording import load, save
from wooedtw.data.segmenting import (
    PLUGIN_GAIT_MARKERS,
    PhaseRule,
    SegmentationError,
    SegmentSignal,
    phases_from_signal,
)

ROOT = Path(__file__).resolve().parents[1]
EXACT = PhaseRule(smooth_frames=1, baseline_s=0.5)  # no smoothing: starts by hand


def starts(seg):
    return [0, *(np.flatnonzero(np.diff(seg)) + 1).tolist()]


def bump(height=100.0, rest=50, ramp=50, hold=30, base=0.0):
    """Rest, a linear ramp to `height`, a hold, a ramp back, rest (frames at 100 Hz)."""
    up = np.linspace(0, height, ramp + 1)[1:]
    return base + np.concatenate([np.zeros(rest), up, np.full(hold, height), up[::-1][1:],
                                  np.zeros(rest + 1)])


# ---------------------------------------------------------------------------------------
# the event rule


def test_rule_finds_the_events_of_a_rise_by_hand():
    s = bump()  # frames 50..99 ramp up (2 per frame), 100..129 hold at 100, 130..178 down
    seg = phases_from_signal(s, 100.0, EXACT, "x", "rise")
    # leave: first frame >= 10 is 54 (value 10); bottom: first >= 90 is 94;
    # last >= 90 is 134 (value 90), so 'hold' ends at 135; last >= 10 is 174, so 175
    assert starts(seg) == [0, 54, 94, 135, 175]


def test_a_drop_is_a_rise_upside_down():
    s = bump(base=900.0) + np.sin(np.arange(230)) * 0.3
    rise = phases_from_signal(s, 100.0, PhaseRule(), "x", "rise")
    drop = phases_from_signal(-s, 100.0, PhaseRule(), "x", "drop")
    np.testing.assert_array_equal(rise, drop)


def test_rule_needs_the_direction_the_signal_moves():
    with pytest.raises(SegmentationError, match=r"drops only 0\.0 mm from rest"):
        phases_from_signal(bump(), 100.0, EXACT, "rec", "drop", min_range=30)


@pytest.mark.parametrize(
    ("signal", "message"),
    [
        (bump(height=4.0), r"rec: rises only 4\.0 mm from rest \(min_range 30 mm\)"),
        (np.concatenate([np.linspace(30, 0, 20), bump()]),
         r"already 30% of the way at its first frame"),
        (bump()[:120], r"still 100% of the way at its last frame \(no return\)"),
        (np.full(200, np.nan), "no usable frame"),
    ],
    ids=["noise", "starts-moving", "no-return", "all-missing"],
)
def test_rule_refuses_what_is_not_a_movement(signal, message):
    with pytest.raises(SegmentationError, match=message) as info:
        phases_from_signal(signal, 100.0, EXACT, "rec", "rise", min_range=30)
    if "only" in message:
        assert info.value.excursion == pytest.approx(4.0)


def test_rule_fills_missing_frames():
    s = bump()
    gappy = s.copy()
    gappy[60:70] = np.nan  # a dropout inside the ramp: interpolated, the events stay
    np.testing.assert_array_equal(phases_from_signal(gappy, 100.0, EXACT, "x", "rise"),
                                  phases_from_signal(s, 100.0, EXACT, "x", "rise"))


# ---------------------------------------------------------------------------------------
# signals


def test_signal_config_presets_and_errors():
    pelvis = SegmentSignal.from_dict({})
    assert pelvis == SegmentSignal.preset("pelvis") == SegmentSignal.from_dict(
        {"preset": "pelvis"})
    assert pelvis.markers == ("LASI", "RASI", "LPSI", "RPSI") and pelvis.direction == "drop"
    toe = SegmentSignal.from_dict({"markers": "RTOE", "side": "either"})
    assert toe.markers == ("RTOE",) and toe.direction == "auto" and toe.unit == "mm"
    assert toe.mirrored().markers == ("LTOE",) and toe.smallest_range == 30
    arm = SegmentSignal.from_dict({"angle": "Right shoulder", "component": "X",
                                   "side": "either"})
    assert arm.mirrored().angle == "Left shoulder" and arm.smallest_range == 10
    assert SegmentSignal.from_dict({"preset": "pelvis", "min_range": 5}).min_range == 5
    for bad, message in [
        ({"markers": ["RTOE"], "angle": "Pelvis"}, "exactly one of markers, distance or angle"),
        ({"distance": ["RTOE"]}, "needs two markers"),
        ({"markers": ["C7"], "side": "either"}, "C7 z has no mirror"),
        ({"markers": ["RTOE"], "direction": "up"}, "drop, rise or auto"),
        ({"markers": ["RTOE"], "axis": "w"}, "not one of x, y, z"),
        ({"marker": ["RTOE"]}, r"unknown keys \['marker'\]"),
        ({"preset": "knee"}, "unknown preset 'knee'"),
    ]:
        with pytest.raises(ValueError, match=message):
            SegmentSignal.from_dict(bad)
    with pytest.raises(ValueError, match="unknown marker 'LBAK'"):  # RBAK has no mirror
        SegmentSignal.from_dict({"markers": ["RBAK"], "side": "either"}).check_names(
            PLUGIN_GAIT_MARKERS, uiprmd.UIPRMD_SEGMENTS)


def test_signal_extraction():
    t = 40
    rng = np.random.default_rng(3)
    pos = rng.normal(500, 50, size=(t, 39, 3))
    ang = rng.normal(0, 20, size=(t, 39, 3))
    lasi, rasi = PLUGIN_GAIT_MARKERS.index("LASI"), PLUGIN_GAIT_MARKERS.index("RASI")
    pos[5, lasi] = 0  # a zero-filled marker is missing: the mean of the others remains
    two = SegmentSignal(markers=("LASI", "RASI"))
    s = two.extract(ang, pos)
    np.testing.assert_allclose(s[6], pos[6, [lasi, rasi], 2].mean())
    assert s[5] == pos[5, rasi, 2]
    d = SegmentSignal(distance=("LASI", "RASI")).extract(ang, pos)
    np.testing.assert_allclose(d[7], np.linalg.norm(pos[7, lasi] - pos[7, rasi]))
    assert np.isnan(d[5])
    k = uiprmd.UIPRMD_SEGMENTS.index("Right shoulder")
    ang[:, k, 1] = np.concatenate([np.linspace(150, 179, 20), np.linspace(-179, -150, 20)])
    ang[10, k] = 0  # a zero-filled triple is missing, the Euler wrap-around is unwrapped
    a = SegmentSignal(angle="Right shoulder", component="X").extract(
        ang, pos, uiprmd.UIPRMD_SEGMENTS)
    assert np.isnan(a[10]) and np.nanmax(np.abs(np.diff(a))) < 5 and a[-1] == pytest.approx(210)


def _write_uiprmd(folder: Path, files: dict, original: bool) -> None:
    """A UI-PRMD folder of made-up recordings: `files` maps 'm06_s01_e01' to (angles,
    positions) arrays (T, 39, 3); laid out as the data set comes or as ../shared is."""
    sub = ("Segmented Movements/Vicon/Angles", "Segmented Movements/Vicon/Positions") \
        if original else ("vicon/angles", "vicon/positions")
    for d in sub:
        (folder / d).mkdir(parents=True, exist_ok=True)
    for name, (ang, pos) in files.items():
        for d, kind, arr in ((sub[0], "angles", ang), (sub[1], "positions", pos)):
            text = "\n".join(",".join(f"{v:.6f}" for v in row) for row in arr.reshape(len(arr),
                                                                                      -1))
            path = folder / d / f"{name}_{kind}.txt"
            if original:
                path.write_text(text + "\n")
            else:
                Path(f"{path}.gz").write_bytes(gzip.compress(text.encode() + b"\n"))


def _leg_raises(n_subjects=4, rng=None):
    """Made-up leg raises: the right ankle rises for even subjects, the left for odd ones;
    the pelvis sways by 2 mm."""
    rng = rng or np.random.default_rng(0)
    files = {}
    for s in range(1, n_subjects + 1):
        for e in (1, 2):
            lift = bump(height=800 + 50 * e) + rng.normal(0, 0.5, 230)
            pos = np.full((230, 39, 3), 100.0) + rng.normal(0, 0.5, (230, 39, 3))
            pos[:, 23:27, 2] = 950 + 2 * np.sin(np.arange(230) / 9)[:, None]
            side = "RANK" if s % 2 == 0 else "LANK"
            pos[:, PLUGIN_GAIT_MARKERS.index(side), 2] = 80 + lift
            ang = rng.normal(0, 1, (230, 39, 3)) + 5
            files[f"m06_s{s:02d}_e{e:02d}"] = (ang, pos)
    return files


@pytest.mark.parametrize("original", [False, True], ids=["lower-case", "as-published"])
def test_reader_either_side_auto_direction_and_layouts(tmp_path, original):
    _write_uiprmd(tmp_path, _leg_raises(), original)
    opt = uiprmd.UIPRMDOptions(movement="m06", signal=SegmentSignal.from_dict(
        {"markers": ["RANK"], "side": "either"}))
    ds = uiprmd.read_uiprmd(tmp_path, opt)
    assert len(ds) == 8 and ds.signal == "RANK z or its mirror, rises"
    for r in ds:
        side = "RANK" if int(r.subject[1:]) % 2 == 0 else "LANK"
        assert r.signal_label == f"{side} z (mm)"
        found = starts(r.segments)
        assert abs(found[1] - 54) <= 1 and abs(found[2] - 94) <= 1  # as bump() has them
    # the pelvis only sways: refused, in one line naming action, recording, range, share
    with pytest.raises(ValueError) as info:
        uiprmd.read_uiprmd(tmp_path, uiprmd.UIPRMDOptions(movement="m06", name="raise"))
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("raise: 8 of 8 recordings (100%)")
    assert "m06_s01_e01: drops only" in msg and "mm" in msg and "min_share" in msg


def test_reader_leaves_out_a_few_when_allowed_and_says_so(tmp_path):
    files = _leg_raises()
    ang, pos = files["m06_s02_e02"]
    pos[:, PLUGIN_GAIT_MARKERS.index("RANK"), 2] = 80.0  # this one does not move
    _write_uiprmd(tmp_path, files, original=False)
    sig = SegmentSignal.from_dict({"markers": ["RANK"], "side": "either"})
    with pytest.raises(ValueError, match=r"m06: 1 of 8 recordings \(12%\).*m06_s02_e02"):
        uiprmd.read_uiprmd(tmp_path, uiprmd.UIPRMDOptions(movement="m06", signal=sig))
    said = []
    ds = uiprmd.read_uiprmd(tmp_path, uiprmd.UIPRMDOptions(movement="m06", signal=sig,
                                                           min_share=0.85), report=said.append)
    assert len(ds) == 7 and [e[0] for e in ds.excluded] == ["m06_s02_e02"]
    assert said[0] == "m06: segment signal RANK z: direction auto chose rises"
    assert said[1].startswith("m06: left out m06_s02_e02: rises only")
    assert said[-1] == "m06: left out 1 of 8 recordings (12%; min_share 0.85)"
    back = load(save(ds, tmp_path / "out"))  # the signal and the left-out list are kept
    assert back.excluded == ds.excluded and back.signal == ds.signal
    np.testing.assert_array_equal(back.recordings[0].signal, ds.recordings[0].signal)
    assert back.recordings[0].signal_label == ds.recordings[0].signal_label


def test_reader_names_a_missing_layout(tmp_path):
    with pytest.raises(ValueError, match="no UI-PRMD vicon angles folder.*Segmented Movements"):
        uiprmd.read_uiprmd(tmp_path)


# ---------------------------------------------------------------------------------------
# real recordings


@needs_uiprmd
def test_pelvis_preset_keeps_the_labels_of_m01_m03_m05():
    """Bit for bit against the labels the pelvis rule gave before it became a preset
    (tests/baselines/uiprmd-segment-starts.csv, made with that code)."""
    base = pd.read_csv(ROOT / "tests" / "baselines" / "uiprmd-segment-starts.csv")
    rows = []
    for movement in ("m01", "m03", "m05"):
        for r in uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement=movement)):
            rows.append((r.id, r.n_frames, *starts(r.segments)))
    pd.testing.assert_frame_equal(pd.DataFrame(rows, columns=base.columns), base)


@needs_uiprmd
def test_noise_is_refused_on_real_recordings(tmp_path, capsys):
    """Shoulder abduction (m07) keeps the pelvis still: the pelvis rule must refuse it."""
    with pytest.raises(ValueError) as info:
        uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(movement="m07"))
    msg = str(info.value)
    assert msg.startswith("m07: 100 of 100 recordings (100%) cannot be segmented by mean of "
                          "LASI, RASI, LPSI, RPSI z (drop), e.g. m07_s01_e01: drops only")
    moved = [float(x) for x in msg.split("the refused ones move ")[1].split(" mm")[0].split("-")]
    assert 0 <= moved[0] <= moved[1] < 10  # millimetres of sway
    out = tmp_path / "m07"
    code = cli(["ingest", "--format", "ui-prmd", str(UIPRMD), str(out), "--movement", "m07"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and err[-1].startswith("error: m07: 100 of 100") and not out.exists()


@needs_uiprmd
@pytest.mark.parametrize(
    ("movement", "signal", "moving"),
    [("m06", {"markers": ["RANK"], "direction": "rise", "side": "either"}, "ANK z"),
     ("m07", {"angle": "Right shoulder", "component": "X", "direction": "rise",
              "side": "either"}, "shoulder X angle")],
)
def test_limb_movements_are_segmented_on_the_moving_side(movement, signal, moving):
    ds = uiprmd.read_uiprmd(UIPRMD, uiprmd.UIPRMDOptions(
        movement=movement, signal=SegmentSignal.from_dict(signal)))
    assert len(ds) == 100 and not ds.excluded
    left = {r.subject for r in ds if r.signal_label.startswith("L")}
    assert left == {"s07", "s10"}  # the two subjects who use the left limb (checked by eye)
    assert all(moving in r.signal_label for r in ds)
    share = np.bincount(np.concatenate([r.segments for r in ds])) / sum(r.n_frames for r in ds)
    assert share.min() > 0.08  # every segment is a real part of the movement


@needs_uiprmd
def test_the_data_sets_own_layout_reads_the_same(tmp_path):
    """A small copy laid out as UI-PRMD is published: 'Segmented Movements/Vicon/Angles',
    upper-case folders, uncompressed .txt files."""
    src = UIPRMD / "vicon"
    for kind in ("angles", "positions"):
        dst = tmp_path / "Segmented Movements" / "Vicon" / kind.title()
        dst.mkdir(parents=True)
        for p in sorted((src / kind).glob("m06_s0[12]_e0[1-3]_*")):
            (dst / p.name[:-3]).write_bytes(gzip.decompress(p.read_bytes()))
    lower = tmp_path / "lower" / "vicon"
    for kind in ("angles", "positions"):
        (lower / kind).mkdir(parents=True)
        for p in sorted((src / kind).glob("m06_s0[12]_e0[1-3]_*")):
            shutil.copy(p, lower / kind / p.name)
    opt = uiprmd.UIPRMDOptions(movement="m06", signal=SegmentSignal.from_dict(
        {"markers": ["RANK"], "side": "either"}))
    for root in (tmp_path, tmp_path / "Segmented Movements"):
        a, b = uiprmd.read_uiprmd(root, opt), uiprmd.read_uiprmd(tmp_path / "lower", opt)
        assert len(a) == len(b) == 6
        for x, y in zip(a, b, strict=True):
            assert x.id == y.id
            np.testing.assert_array_equal(x.rotations, y.rotations)
            np.testing.assert_array_equal(x.segments, y.segments)


# ---------------------------------------------------------------------------------------
# the look before the study


def test_info_segments_draws_the_signal(tmp_path, capsys):
    _write_uiprmd(tmp_path / "raw", _leg_raises(), original=False)
    data = tmp_path / "ds"
    assert cli(["ingest", "--format", "ui-prmd", str(tmp_path / "raw"), str(data),
                "--movement", "m06", "--signal", 'markers=["RANK"]', "--signal",
                "side=either"]) == 0
    png = tmp_path / "fig" / "segments.png"
    assert cli(["info", str(data), "--segments", str(png), "--sample", "3"]) == 0
    table = pd.read_csv(png.with_suffix(".csv"))
    assert png.stat().st_size > 10_000 and table.recording.nunique() == 3
    assert table.subject.nunique() == 3  # the sample is spread over the subjects
    ds = load(data)
    r = ds[table.recording.iloc[0]]
    t = table[table.recording == r.id]
    np.testing.assert_allclose(t.signal, r.signal)
    assert list(t.segment) == [ds.segment_names[k] for k in r.segments]
    save(synth.generate(synth.SquatConfig(n_subjects=3, n_recordings=3)), tmp_path / "sq")
    capsys.readouterr()
    assert cli(["info", str(tmp_path / "sq"), "--segments", str(png)]) == 2
    assert "holds no segment signal" in capsys.readouterr().err


@needs_uiprmd
def test_workflow_refuses_noise_before_the_study(tmp_path):
    """An action whose signal does not move stops at its data set: no folds, no weights."""
    cfg = yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())
    cfg["actions"] = [{"name": "abduction", "source": "ui-prmd", "movement": "m07",
                       "path": str(UIPRMD)}]
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(tmp_path), "--cores", "1", "--configfile", str(path)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode != 0
    log = (tmp_path / cfg["logs"] / "dataset" / "abduction.log").read_text()
    assert "abduction: 100 of 100 recordings (100%) cannot be segmented" in log
    assert not (tmp_path / cfg["results"] / "abduction" / "dataset").exists()
    assert not (tmp_path / cfg["results"] / "abduction" / "folds.csv").exists()


def test_workflow_checks_the_signal_before_any_job(tmp_path):
    cfg = yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())
    cfg["actions"] = [{"name": "raise", "source": "ui-prmd", "movement": "m06",
                       "signal": {"markers": ["RANK"], "angle": "Right femur"}}]
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(tmp_path), "--cores", "1", "--configfile", str(path), "-n"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode != 0
    assert "actions.raise: signal: name exactly one of markers, distance or angle" in (
        res.stderr + res.stdout)


def test_info_lists_what_moves_per_side(tmp_path, capsys):
    """The made-up leg raises move the ankles' heights (about 850 mm) and nothing else
    much: `wooedtw info FOLDER --movement` lists them first, with their sides."""
    _write_uiprmd(tmp_path, _leg_raises(), False)
    table = uiprmd.what_moves(tmp_path, "m06")
    markers = table[table.kind == "marker"]
    top = markers.head(2)
    assert set(top.name) == {"RANK", "LANK"} and set(top.component) == {"z"}
    assert set(top.side) == {"left", "right"} and (top.range_p90 > 700).all()
    assert (top.range_median < top.range_p90).all()  # half the subjects use each leg
    assert markers.iloc[2].range_p90 < 10  # the rest only noise
    assert table[(table.kind == "marker") & (table.name == "C7")].side.iloc[0] == "midline"
    assert cli(["info", str(tmp_path), "--movement", "m06", "--top", "3"]) == 0
    out = capsys.readouterr().out
    assert "markers of m06 that move most" in out and "LANK" in out
    assert cli(["info", str(tmp_path), "--movement", "m02"]) == 2  # no such files


def test_the_root_height_comes_as_a_vector_channel(tmp_path):
    from wooedtw.data.channels import unlift

    _write_uiprmd(tmp_path, _leg_raises(), False)
    opt = uiprmd.UIPRMDOptions(movement="m06", root_height=True, signal=SegmentSignal(
        markers=("RANK",), direction="rise", side="either"))
    ds = uiprmd.read_uiprmd(tmp_path, opt)
    assert ds.joint_names[-1] == "root height" and len(ds.joint_names) == 20
    assert ds.channels[-1].kind == "vector" and ds.channels[0].kind == "rotation"
    h = unlift(ds.recordings[0].rotations[:, -1], 1000.0)
    assert np.allclose(h[:, :2], 0) and np.allclose(h[:, 2], 950, atol=3)  # the pelvis
    refl = ds.mirror()
    assert refl.axes[-1] == "none" and refl.apply(ds.recordings[0].rotations)[:, -1].tolist() \
        == ds.recordings[0].rotations[:, -1].tolist()
    back = load(save(ds, tmp_path / "ds"))
    assert back.channels == ds.channels and back.reflection == ds.reflection
