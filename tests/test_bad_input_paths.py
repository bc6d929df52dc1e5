"""Bad input on the paths of own recordings and camera pose: each case of
``tests/bad_inputs.py``'s `PATH_CASES` end to end through the command line (one line on
stderr naming the file, line, frame or option, exit 2, nothing written; or the valid
answer), and generated inputs for the landmark readers (.npy, .csv, .jsonl), annotation
tables and landmark stream lines: a reading, frames, or one-line ValueError, never
another exception."""

from __future__ import annotations

import io
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).parent))
import bad_inputs  # noqa: E402
from test_bad_input import GENERATED, _json_values, _lines, _run  # noqa: E402


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return bad_inputs.build_work(tmp_path_factory.mktemp("bad-work"))


def _tree(root: Path) -> dict[str, int]:
    """Every path below `root` (hidden temporaries too) and its size."""
    return {str(p): (p.stat().st_size if p.is_file() else -1)
            for p in root.rglob("*") if not p.is_symlink() and (p.is_file() or p.is_dir())}


def _needs(case) -> str | None:
    """Why `case` cannot run here (the physio-imu data set it copies), or None."""
    if case.name.startswith("physio-annotations-header") and not bad_inputs.PHYSIO.is_dir():
        return f"physio-imu data not found at {bad_inputs.PHYSIO}"
    return None


@pytest.mark.parametrize("case", bad_inputs.PATH_CASES,
                         ids=[c.name for c in bad_inputs.PATH_CASES])
def test_each_bad_input_of_the_new_paths(case, work, monkeypatch, capsys):
    """Refused: exit 2, one line starting 'error: ' that names the file, line, frame or
    option, and nothing written (no output, no temporary left); or the valid answer."""
    if (why := _needs(case)) is not None:
        pytest.skip(why)
    if case.stdout:  # standard output to a device: as a user's shell redirects it
        out = bad_inputs.run_case(case, work, timeout=300)
        assert out.ok(case), out.describe(case)
        return
    argv, stdin = case.make(work)
    before = _tree(work)
    try:
        code, out, err = _run(argv, stdin, monkeypatch, capsys)
    except SystemExit as exc:  # argparse's refusal of the command line
        code, err = exc.code, capsys.readouterr().err
        out = ""
    lines = [x for x in err.splitlines() if x.strip()]
    if case.expect == "reported":
        assert code == 0, err
        assert case.names in err or case.names in out
        return
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert case.names in lines[0], lines[0]
    assert "Traceback" not in err
    after = _tree(work)
    assert sorted(set(after) - set(before)) == []  # nothing written, not even a temporary
    assert all(after[p] == n for p, n in before.items() if p in after)
    if not (argv[0] == "monitor" and "--format" not in argv):
        assert out == ""  # a stream's frames before the bad line were answered, as sent


def test_a_full_disk_inside_a_folder_names_the_folder(tmp_path):
    """A write that names no file (numpy's zip writer on a full disk) is named by the
    folder wanted, and the temporary folder is gone."""
    import errno

    from wooedtw.data.files import folder_in_place

    with pytest.raises(OSError) as got:
        with folder_in_place(tmp_path / "ds") as tmp:
            (tmp / "a").write_text("x")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert got.value.filename == str(tmp_path / "ds")
    assert list(tmp_path.iterdir()) == []


def test_stdout_to_a_full_disk_is_named(monkeypatch, capsys):
    """The command's own output to a full disk: one line naming <stdout>, exit 2."""
    import errno

    from wooedtw.cli._common import run

    class Full(io.StringIO):
        def flush(self):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    class Args:
        command = "x"

    def command(args):
        print("wrote it")
        return 0

    monkeypatch.setattr(sys, "stdout", Full())
    assert run(command, Args()) == 2
    assert capsys.readouterr().err.strip() == "error: <stdout>: No space left on device"


# generated inputs of the new paths: landmark files, annotation tables, landmark lines ---

def _landmark_arrays():
    dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.complex128, np.bool_,
                              np.uint8])
    shapes = st.tuples(st.integers(0, 40), st.sampled_from([33, 12]),
                       st.sampled_from([3, 4, 2]))
    values = st.sampled_from([0.0, 0.5, 1.0, -1.0, 5.0, 320.0, np.nan, np.inf, 1e300])
    return st.tuples(dtypes, shapes, values, st.floats(0, 1), st.integers(0, 2**32 - 1))


def _array_of(dtype, shape, value, share, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(0, 640, shape)
    a[rng.random(shape) < share * 0.5] = value
    if len(shape) == 3 and shape[2] == 4:
        a[..., 3] = np.clip(a[..., 3] / 640, 0, 1)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.asarray(a).astype(dtype)


def _read_landmarks(path):
    """The landmarks reader on `path`: its takes, or the ValueError (one line naming the
    file); any other exception fails the test."""
    from wooedtw.data.readers import ReadOptions, reader

    try:
        return reader("landmarks").takes(path, ReadOptions(frame_rate=30.0))
    except ValueError as exc:
        msg = str(exc)
        assert "\n" not in msg and msg.startswith(str(path)), msg
        event("refused")
        return exc


def _whole(takes):
    """A reading of landmarks: frames of unit 4-vectors or NaN, someone in view."""
    event("read")
    for t in takes:
        good = np.isfinite(t.frames).all(axis=2)
        assert good.any()
        n = np.linalg.norm(t.frames, axis=2)
        assert np.all(np.abs(n[good] - 1) < 1e-6)


@GENERATED
@given(spec=_landmark_arrays())
def test_a_generated_landmarks_array_is_read_whole_or_refused(spec, tmp_path_factory):
    path = tmp_path_factory.mktemp("lmnpy") / "a.npy"
    np.save(path, _array_of(*spec))
    got = _read_landmarks(path)
    if not isinstance(got, ValueError):
        _whole(got)


@GENERATED
@given(suffix=st.sampled_from([".npy", ".csv", ".jsonl"]), data=st.one_of(
    st.binary(max_size=400), st.text(max_size=400).map(str.encode)), head=st.booleans())
def test_any_bytes_as_a_landmarks_file_are_read_whole_or_refused(suffix, data, head,
                                                                 tmp_path_factory):
    """Arbitrary bytes named .npy, .csv or .jsonl (after a valid beginning, with `head`):
    a reading of landmarks, or one ValueError naming the file."""
    import io

    path = tmp_path_factory.mktemp("lmbytes") / f"a{suffix}"
    start = b""
    if head:
        pts = np.random.default_rng(1).uniform(0, 640, (3, 33, 3)).round(2)
        if suffix == ".npy":
            buf = io.BytesIO()
            np.save(buf, pts)
            start = buf.getvalue()[:80]
        elif suffix == ".jsonl":
            start = "".join(json.dumps(p.tolist()) + "\n" for p in pts).encode()
        else:
            from wooedtw.data.landmarks import MEDIAPIPE

            start = (",".join(f"{n}_{a}" for n in MEDIAPIPE for a in "xyz") + "\n").encode()
    path.write_bytes(start + data)
    got = _read_landmarks(path)
    if not isinstance(got, ValueError):
        _whole(got)


def _landmark_doc():
    number = st.one_of(st.floats(), st.integers(-10**400, 10**400), st.none(),
                       st.sampled_from([0.5, 1.0, 5.0, -1.0, 320.0]))
    point = st.lists(number, min_size=2, max_size=5)
    frame = st.one_of(st.lists(point, min_size=33, max_size=33), st.lists(point, max_size=3),
                      st.none(), st.just([]), _json_values())
    return st.one_of(frame, st.fixed_dictionaries(
        {"landmarks": frame}, optional={"time": st.one_of(number, st.text(max_size=3))}))


@GENERATED
@given(docs=st.lists(_landmark_doc(), min_size=0, max_size=6), good=st.integers(0, 40))
def test_a_generated_landmarks_jsonl_is_read_whole_or_refused(docs, good, tmp_path_factory):
    """Generated lines among `good` valid ones (times in seconds): read whole (someone in
    view, every value checked) or one ValueError naming the file."""
    pts = np.random.default_rng(good).uniform(0, 640, (good, 33, 3)).round(2)
    lines = [json.dumps(p.tolist()) for p in pts]
    for k, d in enumerate(docs):
        lines.insert(k * 3 % (len(lines) + 1), json.dumps(d))
    path = tmp_path_factory.mktemp("lmjsonl") / "a.jsonl"
    path.write_text("\n".join(lines) + "\n")
    got = _read_landmarks(path)
    if not isinstance(got, ValueError):
        _whole(got)


@GENERATED
@given(cells=st.lists(st.one_of(st.sampled_from(["", "nan", "inf", "-1", "5", "1e400",
                                                 "1" + "0" * 401, "abc", "0.5"]),
                                st.floats().map(repr)), min_size=1, max_size=6),
       drop=st.booleans(), twice=st.booleans(), scale=st.sampled_from([1.0, 1000.0, 1e-3]))
def test_a_generated_landmarks_csv_is_read_whole_or_refused(cells, drop, twice, scale,
                                                            tmp_path_factory):
    from wooedtw.data.landmarks import MEDIAPIPE

    pts = np.random.default_rng(len(cells)).uniform(0, 640, (30, 33, 3))
    names = [n for n in MEDIAPIPE if not (drop and n == "nose")]
    head = ["time"] + [f"{n}_{a}" for n in names for a in "xyz"] + ["nose_x"] * twice
    rows = [[f"{k / 30 * scale:.6f}"] + [f"{x:.2f}" for n in names
                                         for x in pts[k, MEDIAPIPE.index(n)]]
            + ["1"] * twice for k in range(30)]
    for i, c in enumerate(cells):
        rows[(7 * i) % 30][1 + (11 * i) % (len(head) - 1 - twice)] = c
    path = tmp_path_factory.mktemp("lmcsv") / "a.csv"
    path.write_text("\n".join(",".join(r) for r in [head, *rows]) + "\n")
    got = _read_landmarks(path)
    if not isinstance(got, ValueError):
        _whole(got)


_CELLS = st.one_of(st.sampled_from(["", "0", "1", "20", "20.5", "-3", "1e400", "nan", "x",
                                    "1" + "0" * 401, "a/b", "..", "ra\x00ise", "left",
                                    "rec", "0.4"]),
                   st.integers(-5, 200).map(str), st.floats(-1, 10).map(repr),
                   st.text(max_size=4))


@GENERATED
@given(data=st.data())
def test_a_generated_annotation_table_is_executions_or_one_line(data, tmp_path_factory):
    """Any table: executions inside the recording, in order, at least two frames each,
    labels that name folders apart; or one ValueError naming the file."""
    import csv

    from wooedtw.data.annotated_takes import label_folders
    from wooedtw.data.annotations import annotations_of, read_table

    columns = data.draw(st.one_of(
        st.sampled_from([["start", "end", "label"], ["start_s", "end_s", "label"],
                         ["start", "end", "start_s", "end_s", "label"],
                         ["recording", "start", "end", "label", "side"]]),
        st.lists(st.sampled_from(["recording", "start", "end", "start_s", "end_s", "label",
                                  "type", "side", "other"]), min_size=1, max_size=7,
                 unique=True)))
    n = data.draw(st.integers(0, 5))
    starts = [20 * k + data.draw(st.integers(0, 6)) for k in range(n)]
    rows = []
    for k, a in enumerate(starts):
        b = a + data.draw(st.integers(1, 18))
        good = {"start": str(a), "end": str(b), "start_s": f"{a / 25:g}",
                "end_s": f"{b / 25:g}", "label": data.draw(st.sampled_from(
                    ["raise"] * 6 + ["スクワット", "a/b", "a b", "Raise"])),
                "recording": "rec", "side": "left", "type": "correct", "other": ""}
        rows.append([good[c] if data.draw(st.integers(0, 20)) else data.draw(_CELLS)
                     for c in columns])
        if k == 0 and data.draw(st.booleans()):
            rows[-1] = [data.draw(_CELLS) for _ in columns]
    path = tmp_path_factory.mktemp("ann") / "ann.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        w.writerows(rows)
    try:
        notes = annotations_of(path, read_table(path), 120, 25.0, label="raise")
        folders = label_folders(set(notes.label))
    except ValueError as exc:
        assert "\n" not in str(exc), exc
        assert str(exc).startswith((str(path), "label")), exc
        event("refused")
        return
    event("read")
    assert (notes.first >= 0).all() and (notes.last <= 119).all()
    assert (notes.last > notes.first).all() and (np.diff(notes.first) >= 0).all()
    assert len(set(folders.values())) == len(folders)


@pytest.fixture(scope="module")
def landmark_monitor(work):
    from wooedtw.live.templates_file import TemplateSet

    return TemplateSet.load(bad_inputs._lm_ready(work) / "t.json")


@GENERATED
@given(docs=st.lists(st.one_of(_landmark_doc(), _lines().map(lambda b: b.decode(
    "utf-8", errors="replace"))), min_size=1, max_size=6), strict=st.booleans(),
       bom=st.booleans())
def test_any_landmark_stream_line_is_a_frame_or_one_stream_error(landmark_monitor, docs,
                                                                 strict, bom):
    """Lines to a monitor of landmark templates: nobody in view (null, [], {"landmarks":
    null}) is a frame, under --strict too; anything else is a frame, a missing frame or
    (strict) one StreamError naming the line; a byte-order mark opens the first line."""
    from wooedtw.live.stream import StreamError, run_stream

    lines = [(d if isinstance(d, str) else json.dumps(d)).replace("\n", " ").replace(
        "\r", " ").encode() + b"\n" for d in docs]
    if bom:
        lines[0] = b"\xef\xbb\xbf" + lines[0]
    counted = sum(1 for ln in lines if ln.removeprefix(b"\xef\xbb\xbf").strip()
                  and not ln.removeprefix(b"\xef\xbb\xbf").lstrip().startswith(b"#"))
    nobody = sum(1 for d in docs if d is None or d == [] or d == {"landmarks": None})
    out = io.StringIO()
    try:
        n = run_stream(landmark_monitor.monitor(), lines, out, strict=strict, source="gen")
    except StreamError as exc:
        assert strict and str(exc).startswith("gen: line ") and "\n" not in str(exc)
        event("refused")
        return
    event("read")
    assert n == counted >= nobody
