"""Every reader refuses what it cannot read (issue 32): generated cut, mutated and extended
files of each format give either a whole reading or one ValueError naming the file, never
another exception; a file that declares its length (C3D's header, BVH's Frames:) is refused
when cut, never read short."""

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).parent))
from test_acclaim import ASF, _raise  # noqa: E402
from test_c3d import _leg_raise, _write  # noqa: E402
from test_data import _write_bvh  # noqa: E402

from wooedtw.data.readers import ReadOptions, reader  # noqa: E402

#: examples per test (READER_EXAMPLES=400 with HYPOTHESIS_PROFILE=explore hunts deeper)
FAST = settings(max_examples=int(os.environ.get("READER_EXAMPLES", 40)), deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


_ORIGINALS: dict = {}


@pytest.fixture(scope="module")
def originals(tmp_path_factory):
    """One valid file of each format, as bytes, with the name it is read under (a
    `Files` object, so that a failing example does not print them all)."""
    if not _ORIGINALS:
        _ORIGINALS.update(_make(tmp_path_factory.mktemp("originals")))
    return Files()


class Files:
    def __getitem__(self, fmt):
        return _ORIGINALS[fmt]

    def __repr__(self):
        return "<the original files>"


def _make(root: Path) -> dict:
    pts, an = _leg_raise(left=False, n=60)
    _write(root / "a.c3d", pts, an)
    _write_bvh(root / "a.bvh", np.random.default_rng(1).uniform(-40, 40, (30, 3, 3)))
    (root / "13.asf").write_text(ASF)
    (root / "13_01.amc").write_text(_raise("r", n=40))
    t = np.arange(50) / 25
    rows = ["time,w_acc_x,w_acc_y,w_acc_z,w_gyr_x,w_gyr_y,w_gyr_z"]
    rows += [f"{x:.2f},{np.sin(x):.4f},0.1,9.8,{np.cos(x):.4f},0,0" for x in t]
    (root / "a.csv").write_text("\n".join(rows) + "\n")
    q = ["recording,subject,frame,joint,w,x,y,z"]
    q += [f"r1,s1,{k},{j},1,0,0,0" for k in range(20) for j in ("hip", "knee")]
    (root / "q.csv").write_text("\n".join(q) + "\n")
    # camera pose landmarks: a CSV with times and a JSON-lines file, 40 frames each
    from wooedtw.data.landmarks import MEDIAPIPE

    pts = np.random.default_rng(2).uniform(0, 640, (40, 33, 3))
    head = ["time"] + [f"{n}_{a}" for n in MEDIAPIPE for a in "xyz"]
    lines = [",".join(head)] + [",".join([f"{k / 30:.4f}"] + [f"{x:.2f}" for x in p.ravel()])
                                for k, p in enumerate(pts)]
    (root / "lm.csv").write_text("\n".join(lines) + "\n")
    (root / "lm.jsonl").write_text("".join(
        json.dumps({"time": k / 30, "landmarks": p.round(2).tolist()}) + "\n"
        for k, p in enumerate(pts)))
    np.save(root / "lm.npy", pts)
    return {"landmarks-csv": ("lm.csv", (root / "lm.csv").read_bytes()),
            "landmarks-jsonl": ("lm.jsonl", (root / "lm.jsonl").read_bytes()),
            "landmarks-npy": ("lm.npy", (root / "lm.npy").read_bytes()),
            "c3d": ("a.c3d", (root / "a.c3d").read_bytes()),
            "bvh": ("a.bvh", (root / "a.bvh").read_bytes()),
            "asf-amc": ("13_01.amc", (root / "13_01.amc").read_bytes(), ASF.encode()),
            "imu-table": ("a.csv", (root / "a.csv").read_bytes()),
            "table": ("q.csv", (root / "q.csv").read_bytes())}


def _read(fmt, folder: Path, name: str, data: bytes, skeleton: bytes | None = None):
    """Write `data` as `name` in a fresh `folder` and read it with the format's reader;
    returns the takes, or the ValueError."""
    folder.mkdir(parents=True, exist_ok=True)
    for p in folder.iterdir():
        p.unlink()
    (folder / name).write_bytes(data)
    if skeleton is not None:
        (folder / "13.asf").write_bytes(skeleton)
    opts = ReadOptions(frame_rate=25.0) if fmt in ("table", "landmarks-npy") \
        else ReadOptions()
    try:
        return reader(fmt.split("-")[0] if fmt.startswith("landmarks") else fmt).takes(
            folder, opts)
    except ValueError as exc:
        msg = str(exc)
        assert "\n" not in msg, msg
        assert str(folder) in msg or name in msg or "13.asf" in msg or msg.startswith(
            ("frame rate", "option")), msg
        return exc


FORMATS = ["c3d", "bvh", "asf-amc", "imu-table", "table", "landmarks-csv",
           "landmarks-jsonl", "landmarks-npy"]


@pytest.mark.parametrize("fmt", FORMATS)
def test_the_original_files_read_whole(originals, tmp_path, fmt):
    name, data, *rest = originals[fmt]
    got = _read(fmt, tmp_path / fmt, name, data, *rest)
    assert not isinstance(got, ValueError), got
    assert got[0].n_frames > 10


@pytest.mark.parametrize("fmt", FORMATS)
@FAST
@given(share=st.floats(0.0, 0.999))
def test_a_cut_file_is_refused_or_read_as_far_as_it_says(originals, tmp_path, fmt, share):
    name, data, *rest = originals[fmt]
    cut = data[: int(len(data) * share)]
    got = _read(fmt, tmp_path / fmt, name, cut, *rest)
    if isinstance(got, ValueError):
        return
    whole = _read(fmt, tmp_path / f"{fmt}-whole", name, data, *rest)
    if fmt in ("c3d", "bvh", "landmarks-npy"):  # their headers say how long: never short
        assert got[0].n_frames == whole[0].n_frames, (share, got[0].n_frames)
    else:  # text tables and AMC say no length: a cut at a line ends them there
        assert got[0].n_frames <= whole[0].n_frames


@pytest.mark.parametrize("fmt", FORMATS)
@FAST
@given(data=st.data())
def test_a_mutated_or_extended_file_is_refused_or_read(originals, tmp_path, fmt, data):
    name, raw, *rest = originals[fmt]
    b = bytearray(raw)
    how = data.draw(st.sampled_from(["flip", "word", "append"]))
    if how == "flip":
        at = data.draw(st.integers(0, len(b) - 1))
        b[at] = data.draw(st.integers(0, 255))
    elif how == "word":
        at = data.draw(st.integers(0, len(b) - 1))
        b[at:at] = data.draw(st.sampled_from([b" abc ", b",", b"nan", b"1e400", b"\n",
                                              b"-", b"\xff\xfe"]))
    else:
        b += data.draw(st.binary(min_size=1, max_size=40))
    got = _read(fmt, tmp_path / fmt, name, bytes(b), *rest)
    if not isinstance(got, ValueError):
        take = got[0]
        kinds = [c.kind for c in take.channel_list()]
        good = np.isfinite(take.frames).all(axis=2)
        norms = np.linalg.norm(take.frames, axis=2)
        assert np.all(np.abs(norms[good] - 1) < 1e-6), kinds  # unit 4-vectors or missing


@FAST
@given(value=st.one_of(st.integers(-10**400, 10**400), st.floats(allow_nan=True,
                                                                 allow_infinity=True),
                       st.booleans(), st.text(max_size=5), st.none(),
                       st.lists(st.integers(), max_size=3)))
def test_every_reading_option_takes_a_number_of_its_kind_or_names_the_key(value):
    from wooedtw.data.annotations import AnnotationFormat
    from wooedtw.data.readers.imu_table import ImuReadOptions

    for cls in (ReadOptions, ImuReadOptions, AnnotationFormat):
        for key in [f for f in cls.__dataclass_fields__ if not f.startswith("_")]:
            try:
                cls.from_dict({key: value})
            except ValueError as exc:
                assert str(exc).startswith(f"{cls.section}.{key}"), exc


def test_a_video_of_an_archive_with_nobody_in_view_comes_in_but_not_an_archive_of_only_such(
        tmp_path):
    from wooedtw.data.readers import ReadOptions, reader

    rng = np.random.default_rng(5)
    seen = rng.uniform(0.2, 0.8, size=(40, 33, 3))
    empty = np.full((30, 33, 3), np.nan)
    path = tmp_path / "videos.npz"
    np.savez(path, landmarks=np.concatenate([seen, empty]), offsets=np.array([0, 40, 70]),
             videos=np.array(["a.mp4", "b.mp4"]))
    takes = reader("landmarks").takes(path, ReadOptions(frame_rate=30.0))
    assert [t.id.split("/")[-1] for t in takes] == ["a", "b"]
    assert np.isfinite(takes[0].frames).all() and np.isnan(takes[1].frames).all()
    np.savez(path, landmarks=np.concatenate([empty, empty]), offsets=np.array([0, 30, 60]),
             videos=np.array(["a.mp4", "b.mp4"]))
    with pytest.raises(ValueError, match="nobody in view in any frame of its 2 videos"):
        reader("landmarks").takes(path, ReadOptions(frame_rate=30.0))
