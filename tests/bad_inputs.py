"""The bad inputs a user or a capture program really produces: one place that builds each
one, so the regression tests (``tests/test_bad_input.py``: `CASES`, the readers, stream
and templates; ``tests/test_bad_input_paths.py``: `PATH_CASES`, landmark files, labels,
tables, options, stream lines of landmarks and full disks) and the tables of
``docs/bad-input.md`` try exactly the same inputs.

A case is a name, what it tries, and a function of the work folder that returns the
command line (``wooedtw`` arguments) and optionally the standard input bytes. Expected of
every case: exit code 2 and one line on stderr that starts with ``error:`` and names the
file, line or argument (`Case.names`).

Run as a script, it prints the table for the wooedtw found on ``sys.path`` (``--code
OTHER/src`` runs the commands with another checkout's, on inputs made with this one: the
"before" column)::

    python tests/bad_inputs.py /tmp/bad-work [--only NAME ...] [--code ../old/src]
"""

from __future__ import annotations

import gzip
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

Command = tuple[list[str], bytes | None]


@dataclass(frozen=True)
class Case:
    name: str
    what: str
    make: Callable[[Path], Command]
    names: str  # a word the one line must contain (file, argument, line number)
    #: "refused": exit 2 and one line; "reported": it runs (exit 0) and says `names` on
    #: stderr or in its output (a bad frame marked missing, a bad cell treated as missing)
    expect: str = "refused"
    #: where standard output goes: "" a pipe, or a device path (/dev/full: a full disk)
    stdout: str = ""


def build_work(work: Path) -> Path:
    """A tiny finished study (one action, two folds), its templates file and a session,
    made through the API: the ground every case mutates."""
    work = Path(work)
    if (work / "ready").exists():
        return work
    from wooedtw.data import synth
    from wooedtw.data.recording import save
    from wooedtw.live.template import make_template
    from wooedtw.live.templates_file import save_templates
    from wooedtw.study import training

    work.mkdir(parents=True, exist_ok=True)
    res = work / "results" / "squat"
    ds = synth.generate(synth.SquatConfig(n_subjects=4, n_recordings=8, seed=3))
    ds = ds.renamed("squat")
    save(ds, res / "dataset")
    training.make_folds(res / "dataset", res / "folds.csv", 2, 1)
    for k in (0, 1):
        fold = res / f"fold-{k}"
        training.choose_reference(res / "dataset", res / "folds.csv", k, fold / "reference.json")
        training.variance_weights(res / "dataset", res / "folds.csv", k,
                                  fold / "weights-variance.json")
        for name, recursion in (("weights-cma.json", "plw"), ("weights-cma-plain.json", "plain")):
            training.write_json(fold / name, {
                "fold": k, "method": "cma", "joint_names": list(ds.joint_names),
                "weights": [1.0] * len(ds.joint_names), "recursion": recursion})
    train = [r.id for r in ds if r.subject != ds.subjects[0]]
    save_templates([make_template(ds, train[0], np.ones(len(ds.joint_names)), train[1:4])],
                   work / "t.json")
    frames = ds.recordings[0].rotations.reshape(ds.recordings[0].n_frames, -1)
    (work / "frames.csv").write_text(
        "".join(",".join(f"{v:.6f}" for v in row) + "\n" for row in frames[:40]))
    (work / "ready").write_text("")
    return work


def _frames(work: Path, n: int = 5) -> list[str]:
    return (work / "frames.csv").read_text().splitlines()[:n]


def _templates_with(work: Path, name: str, change: Callable[[dict], None]) -> Path:
    doc = json.loads((work / "t.json").read_text())
    change(doc["templates"][0])
    path = work / f"t-{name}.json"
    path.write_text(json.dumps(doc))
    return path


def _results_with(work: Path, name: str, change: Callable[[Path], None]) -> Path:
    import shutil

    root = work / f"results-{name}"
    if root.exists():
        shutil.rmtree(root)
    shutil.copytree(work / "results", root)
    change(root / "squat")
    return root


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _first_npz(action: Path) -> Path:
    return sorted((action / "dataset" / "recordings").glob("*.npz"))[0]


def _monitor_line(work: Path, line: bytes, strict: bool = False) -> Command:
    body = "\n".join(_frames(work, 3)).encode() + b"\n" + line + b"\n"
    return ["monitor", str(work / "t.json"), *(["--strict"] if strict else [])], body


def _mutated_frames(work: Path, name: str, data: bytes) -> Path:
    path = work / f"frames-{name}.csv"
    path.write_bytes("\n".join(_frames(work, 3)).encode() + b"\n" + data + b"\n")
    return path


#: UI-PRMD's Vicon recordings, read in place; the ingest cases copy a few of them
UIPRMD = Path(os.environ.get("WOOEDTW_UIPRMD", Path(__file__).resolve().parents[2] / "shared"
                             / "data" / "ui-prmd"))


def _uiprmd_copy(work: Path, name: str, change: Callable[[Path], None] | None = None) -> Path:
    """Six squats of two subjects in UI-PRMD's layout, one angle file changed."""
    import shutil

    root = work / f"uiprmd-{name}"
    if root.exists():
        shutil.rmtree(root)
    for kind in ("angles", "positions"):
        (root / "vicon" / kind).mkdir(parents=True)
        for s in ("s01", "s02"):
            for e in ("e01", "e02", "e03"):
                src = UIPRMD / "vicon" / kind / f"m01_{s}_{e}_{kind}.txt.gz"
                shutil.copy(src, root / "vicon" / kind / src.name)
    if change is not None:
        change(root / "vicon" / "angles" / "m01_s01_e02_angles.txt.gz")
    return root


def _landmark_file(work: Path, name: str, text: str | None) -> Path:
    """A landmarks file (`text`, or for None an array of 12 landmarks) in its own folder."""
    folder = work / f"landmarks-{name.split('.')[0]}"
    folder.mkdir(exist_ok=True)
    path = folder / name if not name.endswith(".csv") else work / f"{folder.name}.csv"
    if text is None:
        import numpy as np

        np.save(path, np.zeros((10, 12, 3)))
    else:
        path.write_text(text)
    return path


def _angle_cell(value: str) -> Callable[[Path], None]:
    def change(path: Path) -> None:
        rows = gzip.decompress(path.read_bytes()).decode().splitlines()
        cells = rows[50].split(",")
        cells[3] = value
        rows[50] = ",".join(cells)
        path.write_bytes(gzip.compress(("\n".join(rows) + "\n").encode()))
    return change


def _latin1(path: Path) -> None:
    rows = gzip.decompress(path.read_bytes()).splitlines()
    rows[20] = rows[20].replace(b"2", b"\xb2", 1)
    path.write_bytes(gzip.compress(b"\n".join(rows) + b"\n"))


CASES: list[Case] = [
    # wooedtw monitor
    Case("monitor-huge-int", "a JSON integer too large for a float",
         lambda w: _monitor_line(w, b"[" + b",".join([b"1" + b"0" * 400] * 76) + b"]",
                                 strict=True), "line 4"),
    Case("monitor-deep-json", "a JSON line nested 100 000 deep",
         lambda w: _monitor_line(w, b"[" * 100_000 + b"]" * 100_000, strict=True), "line 4"),
    Case("monitor-huge-int-lenient", "a JSON integer too large for a float, not --strict",
         lambda w: _monitor_line(w, b"[" + b",".join([b"1" + b"0" * 400] * 76) + b"]"),
         '"error": "line 4', "reported"),
    Case("monitor-deep-json-lenient", "a JSON line nested 100 000 deep, not --strict",
         lambda w: _monitor_line(w, b"[" * 100_000 + b"]" * 100_000), '"error": "line 4',
         "reported"),
    Case("monitor-templates-dir", "a folder as the templates path",
         lambda w: (["monitor", str(w), str(w / "frames.csv")], None), "is a folder"),
    Case("monitor-input-dir", "a folder as the input path",
         lambda w: (["monitor", str(w / "t.json"), str(w)], None), "is a folder"),
    Case("monitor-set-type", "--set settle_s=abc (a word for a number)",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv"),
                     "--set", "settle_s=abc"], None), "settle_s"),
    Case("monitor-set-onset", "--set onset=abc",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv"),
                     "--set", "onset=abc"], None), "onset"),
    Case("monitor-set-unknown", "--set nosuch=1 (no such setting)",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv"),
                     "--set", "nosuch=1"], None), "nosuch"),
    Case("monitor-zero-quaternion", "a zero-length quaternion under --strict",
         lambda w: _monitor_line(w, ",".join(["0"] * 4 + _frames(w, 1)[0].split(",")[4:])
                                 .encode(), strict=True), "line 4"),
    Case("monitor-utf8-lenient", "bytes that are not UTF-8 in an input file",
         lambda w: (["monitor", str(w / "t.json"),
                     str(_mutated_frames(w, "latin1", b"\xff\xfe,1,2"))], None),
         '"error": "line 4', "reported"),
    Case("monitor-utf8-file", "bytes that are not UTF-8 in an input file, under --strict",
         lambda w: (["monitor", str(w / "t.json"),
                     str(_mutated_frames(w, "latin1", b"\xff\xfe,1,2")), "--strict"], None),
         "line 4"),
    Case("monitor-frame-rate-0", "a templates file whose frame rate is 0",
         lambda w: (["monitor", str(_templates_with(w, "rate", lambda t: t.update(
             frame_rate=0))), str(w / "frames.csv")], None), "frame_rate"),
    Case("monitor-segment-range", "a templates file with a segment index out of range",
         lambda w: (["monitor", str(_templates_with(w, "seg", lambda t: t.update(
             segments=[9] * len(t["segments"])))), str(w / "frames.csv")], None), "segment"),
    Case("monitor-cost-scale-0", "a templates file with cost_scale 0",
         lambda w: (["monitor", str(_templates_with(w, "scale", lambda t: t.update(
             cost_scale=0))), str(w / "frames.csv")], None), "cost_scale"),
    Case("monitor-nan-weight", "a templates file with a NaN weight",
         lambda w: (["monitor", str(_templates_with(w, "nanw", lambda t: t["weights"]
                     .__setitem__(0, float("nan")))), str(w / "frames.csv")], None),
         "t-nanw.json"),
    Case("monitor-truncated-templates", "a templates file cut in half",
         lambda w: (["monitor", str(_truncated_copy(w / "t.json", w / "t-half.json")),
                     str(w / "frames.csv")], None), "t-half.json"),
    # wooedtw templates
    Case("templates-no-folds", "a study without folds.csv",
         lambda w: (["templates", str(_results_with(w, "nofolds", lambda a: (
             a / "folds.csv").unlink())), "squat", str(w / "out.json")], None), "folds.csv"),
    Case("templates-garbled-folds", "a folds.csv of random text",
         lambda w: (["templates", str(_results_with(w, "garbled", lambda a: (
             a / "folds.csv").write_text("x;y\n\x01\x02\n"))), "squat", str(w / "out.json")],
                    None), "folds.csv"),
    Case("templates-truncated-npz", "a recording file cut in half",
         lambda w: (["templates", str(_results_with(w, "trunc", lambda a: _truncate(
             _first_npz(a)))), "squat", str(w / "out.json")], None), ".npz"),
    Case("info-truncated-npz", "wooedtw info on a recording cut in half",
         lambda w: (["info", str(_results_with(w, "trunc2", lambda a: _truncate(
             _first_npz(a))) / "squat" / "dataset")], None), ".npz"),
    Case("templates-unknown-reference", "a reference id that is not in the data set",
         lambda w: (["templates", str(_results_with(w, "ref", lambda a: _edit_json(
             a / "fold-0" / "reference.json", reference="nosuch"))), "squat",
                     str(w / "out.json")], None), "nosuch"),
    Case("templates-out-dir", "a folder as the output path",
         lambda w: (["templates", str(w / "results"), "squat", str(w)], None), "is a folder"),
    Case("templates-nan-weight", "a NaN among the CMA-ES weights",
         lambda w: (["templates", str(_results_with(w, "nanw", lambda a: _edit_json(
             a / "fold-0" / "weights-cma-plain.json",
             weights=[float("nan")] + [1.0] * 18))), "squat", str(w / "out.json")], None),
         "weights-cma-plain.json"),
    Case("templates-5-weights", "5 weights for 19 joints",
         lambda w: (["templates", str(_results_with(w, "w5", lambda a: _edit_json(
             a / "fold-0" / "weights-cma-plain.json", weights=[1.0] * 5))), "squat",
                     str(w / "out.json")], None), "weights-cma-plain.json"),
    Case("templates-mirror-unknown", "--mirror of an action that is not given",
         lambda w: (["templates", str(w / "results"), "squat", str(w / "out.json"),
                     "--mirror", "nosuch"], None), "--mirror"),
    # wooedtw sessions
    Case("sessions-set-type", "--set reps_per_set=abc",
         lambda w: (["sessions", str(w / "results" / "squat" / "dataset"), str(w / "s1"),
                     "--subject", "s01", "--set", "reps_per_set=abc"], None), "reps_per_set"),
    Case("sessions-out-under-file", "an output folder under a file",
         lambda w: (["sessions", str(w / "results" / "squat" / "dataset"),
                     str(w / "frames.csv" / "s"), "--subject", "s01"], None), "frames.csv"),
    Case("sessions-huge", "reps_per_set=[1,100000] (unbounded work)",
         lambda w: (["sessions", str(w / "results" / "squat" / "dataset"), str(w / "s2"),
                     "--subject", "s01", "--set", "reps_per_set=[1,100000]"], None),
         "reps_per_set"),
    Case("sessions-nan-sway", "sway_deg=NaN",
         lambda w: (["sessions", str(w / "results" / "squat" / "dataset"), str(w / "s3"),
                     "--subject", "s01", "--set", "sway_deg=NaN"], None), "sway_deg"),
    Case("sessions-unknown-subject", "a subject that is not in the data set",
         lambda w: (["sessions", str(w / "results" / "squat" / "dataset"), str(w / "s4"),
                     "--subject", "nosuch"], None), "nosuch"),
    # wooedtw animate
    Case("animate-fps-0", "--fps 0",
         lambda w: (["animate", str(w / "results"), "squat", "s01_r01", str(w / "a.gif"),
                     "--fps", "0"], None), "--fps"),
    Case("animate-fps-negative", "--fps -5",
         lambda w: (["animate", str(w / "results"), "squat", "s01_r01", str(w / "a.gif"),
                     "--fps", "-5"], None), "--fps"),
    # camera pose landmarks (issue 31)
    Case("landmarks-npy-shape", "a .npy of 12 landmarks, not MediaPipe's 33",
         lambda w: (["ingest", "--format", "landmarks", str(_landmark_file(
             w, "lm12.npy", None)), str(w / "ds-lm"), "--annotations",
             str(_landmark_file(w, "reps.csv", "recording,start,end,label\nlm12,0,5,x\n"))],
             None), "lm12.npy"),
    Case("landmarks-jsonl-line", "a JSON line of 2 landmarks in a landmarks file",
         lambda w: (["ingest", "--format", "landmarks", str(_landmark_file(
             w, "lm.jsonl", "[1, 2]\n[1, 2]\n")), str(w / "ds-lmj"), "--annotations",
             str(_landmark_file(w, "reps.csv", "recording,start,end,label\nlm,0,1,x\n"))],
             None), "line 1"),
    Case("count-set-filler", "monitor --count --set filler=-1",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv"), "--count",
                     "--set", "filler=-1"], None), "filler"),
    Case("count-classifier", "monitor --count --classifier off (not a counter setting)",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv"), "--count",
                     "--classifier", "off"], None), "--classifier"),
    # wooedtw ingest
    Case("ingest-found-templates", "--found-templates without physio-imu's --exercise",
         lambda w: (["ingest", "--format", "c3d", str(_file(w, "c3d-found/t.c3d", b"x")),
                     str(w / "ds-found"), "--found-templates", "2"], None),
         "--found-templates: only with --format physio-imu"),
    Case("ingest-found-templates-range", "--found-templates 20 (0-10)",
         lambda w: (["ingest", "--format", "physio-imu", str(w / "no-physio"),
                     str(w / "ds-found2"), "--exercise", "2", "--found-templates", "20"],
                    None), "--found-templates: a count"),
    Case("ingest-nan-cell", "a NaN angle cell in a UI-PRMD file",
         lambda w: (["ingest", "--format", "ui-prmd", str(_uiprmd_copy(
             w, "nan", _angle_cell("nan"))), str(w / "ds-nan")], None),
         "m01_s01_e02_angles.txt.gz", "reported"),
    Case("ingest-inf-cell", "an infinite angle cell in a UI-PRMD file",
         lambda w: (["ingest", "--format", "ui-prmd", str(_uiprmd_copy(
             w, "inf", _angle_cell("inf"))), str(w / "ds-inf")], None),
         "m01_s01_e02_angles.txt.gz", "reported"),
    Case("ingest-gzip-latin1", "bytes that are not UTF-8 inside a gzip angle file",
         lambda w: (["ingest", "--format", "ui-prmd", str(_uiprmd_copy(w, "latin1", _latin1)),
                     str(w / "ds-gz")], None), "m01_s01_e02_angles.txt.gz"),
    Case("ingest-c3d-not-c3d", "a text file named .c3d in a C3D folder",
         lambda w: (["ingest", "--format", "c3d", str(_file(w, "c3d/trial.c3d", b"hello\n" * 90)),
                     str(w / "ds-c3d"), "--signal", 'markers=["RANK"]'], None),
         "trial.c3d: not a readable C3D file"),
    Case("ingest-asf-bad-number", "an ASF bone length that is not a number",
         lambda w: (["ingest", "--format", "asf-amc", str(_acclaim(w)), str(w / "ds-asf"),
                     "--signal", 'markers=["root"]', "--signal", "axis=y"], None),
         "86.asf: line 7: expected 1 number,"),
    Case("info-moves-no-c3d", "wooedtw info --moves on a folder of no format it knows",
         lambda w: (["info", str(_file(w, "empty/readme.txt", b"x")), "--moves"], None),
         "say which format with --format"),
    Case("info-moves-no-amc", "wooedtw info --moves --format asf-amc on a folder without AMC "
         "files", lambda w: (["info", str(_file(w, "empty2/readme.txt", b"x")),
                             "--moves", "--format", "asf-amc"], None),
         "no asf-amc files (.amc) below it"),
    Case("monitor-unknown-vector", "a stream line naming a vector channel the templates lack",
         lambda w: _monitor_line(w, b'{"frame": [], "vectors": {"pelvis": [0, 0, 1]}}',
                                 strict=True), "'pelvis' is no vector channel"),
    # 0.5: whole recordings and annotation tables (docs/own-recordings.md)
    Case("annotations-blank-label", "an annotation table row with an empty label",
         lambda w: _imu_ingest(w, "start,end,label\n0,20,raise\n30,50,\n"),
         "row 3: label is blank"),
    Case("annotations-unknown-recording", "an annotation row naming a recording not read",
         lambda w: _imu_ingest(w, "recording,start,end,label\nnobody,0,20,raise\n"),
         "recording 'nobody' names no recording read"),
    Case("annotations-past-the-end", "an execution ending far past the recording",
         lambda w: _imu_ingest(w, "start,end,label\n0,900,raise\n"),
         "frames past the recording's 120"),
    Case("ingest-manifest-no-path", "a manifest without a path column",
         lambda w: (["ingest", "--format", "asf-amc", str(_file(
             w, "manifest/list.csv", b"file,subject\nrec.amc,p1\n") / "list.csv"),
                     str(w / "out-manifest"), "--annotations", str(_file(
                         w, "manifest/reps.csv", b"start,end,label\n0,5,a\n") / "reps.csv")],
                    None),
         "a manifest needs a 'path' column"),
    Case("ingest-unknown-option", "an option the format does not have",
         lambda w: (["ingest", "--format", "asf-amc", str(_acclaim(w)), str(w / "o"),
                     "--option", "skeletn=13.asf"], None), "--option.skeletn: unknown"),
    Case("templates-from-not-ingested", "templates-from on a folder that is no ingest's",
         lambda w: (["templates-from", str(_file(w, "plain/readme.txt", b"x")),
                     str(w / "t.json")], None), "neither a data set nor an ingest folder"),
    Case("repetitions-bad-signals", "a signals file that is no mapping",
         lambda w: (["repetitions", "--format", "asf-amc", str(_acclaim(w)),
                     str(_file(w, "seg/s.csv", b"start,end,label\n1,2,a\n") / "s.csv"),
                     str(w / "reps.csv"), "--signals",
                     str(_file(w, "sig/s.yaml", b"- just a list\n") / "s.yaml")], None),
         "expected a mapping of label -> signal"),
    Case("monitor-format-no-input", "monitor --format without a recording to replay",
         lambda w: (["monitor", str(w / "t.json"), "--format", "imu-table"], None),
         "--format: name the recording"),
    # issue 32: every reader refuses what it cannot read, every number checked
    Case("ingest-c3d-cut", "a C3D file cut to 84 % of its bytes",
         lambda w: (["ingest", "--format", "c3d", str(_c3d_cut(w)), str(w / "ds-c3d-cut")],
                    None), "frames read, its header says 200"),
    Case("reference-no-such-fold", "wooedtw reference --fold 5 of a study with folds 0, 1",
         lambda w: (["reference", *_study(w), "--fold", "5", str(w / "ref5.json")], None),
         "--fold: 5 is not a fold (folds 0, 1)"),
    Case("weights-no-such-fold", "wooedtw weights --fold 9",
         lambda w: (["weights", *_study(w), "--fold", "9", str(w / "w9.json"), "--method",
                     "variance"], None), "--fold: 9 is not a fold"),
    Case("amc-extra-values", "an AMC bone line with more values than the bone's dofs",
         lambda w: (["info", str(_acclaim_with(w, "extra", "ltibia 0 99 99")), "--moves",
                     "--format", "asf-amc"], None), "ltibia has 3 values"),
    Case("amc-nan", "an AMC value that is NaN",
         lambda w: (["info", str(_acclaim_with(w, "nan", "ltibia nan")), "--moves",
                     "--format", "asf-amc"], None), "'nan' is not 1 finite number"),
    Case("asf-length-unit-0", "an ASF whose length unit is 0",
         lambda w: (["info", str(_acclaim_with(w, "len0", asf=("length 0.45", "length 0"))),
                     "--moves", "--format", "asf-amc"], None), "length unit 0 is not positive"),
    Case("asf-angle-no-value", "an ASF 'angle' line with no value",
         lambda w: (["info", str(_acclaim_with(w, "angle", asf=("angle deg", "angle"))),
                     "--moves", "--format", "asf-amc"], None), "'angle' has no value"),
    Case("asf-dof-r", "an ASF bone with degree of freedom 'r'",
         lambda w: (["info", str(_acclaim_with(w, "dof", asf=("dof rx\n", "dof r\n"))),
                     "--moves", "--format", "asf-amc"], None), "degrees of freedom 'r'"),
    Case("asf-axis-xyq", "an ASF axis order XYQ",
         lambda w: (["info", str(_acclaim_with(w, "xyq", asf=("0 0 0  XYZ", "0 0 0  XYQ"))),
                     "--moves", "--format", "asf-amc"], None), "'XYQ' is not a permutation"),
    Case("stream-true", "a stream line with true for a quaternion component",
         lambda w: _monitor_line(w, json.dumps([[True, 0, 0, 0]] * 19).encode(), strict=True),
         "holds true, not a number"),
    Case("stream-string-number", 'a stream line with "1" for a quaternion component',
         lambda w: _monitor_line(w, json.dumps([["1", 0, 0, 0]] * 19).encode(), strict=True),
         'holds "1", not a number'),
    Case("stream-underscore-number", "a CSV stream line with 1_0 (Python reads it as 10)",
         lambda w: _monitor_line(w, b"1_0," + b",".join([b"0"] * 75), strict=True),
         "'1_0' is not a number"),
    Case("stream-bom-inside", "a byte-order mark at the start of a stream's fourth line",
         lambda w: _monitor_line(w, b"\xef\xbb\xbf" + _frames(w, 1)[0].encode(),
                                 strict=True), "byte-order mark (U+FEFF)"),
    Case("set-401-digits", "monitor --set settle_s=<a 401-digit integer>",
         lambda w: (["monitor", str(w / "t.json"), "--set", "settle_s=1" + "0" * 400],
                    b""), "--set.settle_s: must be finite, got a number of 401 digits"),
    Case("templates-frame-rate-401-digits", "a templates file's frame_rate of 401 digits",
         lambda w: (["monitor", str(_templates_with(w, "fr401", lambda t: t.update(
             frame_rate=int("1" + "0" * 400))))], b""), "frame_rate must be a finite number"),
    Case("templates-turning-ab", 'a templates file with turning: "ab"',
         lambda w: (["monitor", str(_templates_with(w, "turnab", lambda t: t.update(
             turning="ab")))], b""), "turning must be a list of numbers"),
    Case("templates-flag-string", 'a templates file with path_weighting: "false"',
         lambda w: (["monitor", str(_templates_with(w, "pwstr", lambda t: t.update(
             path_weighting="false")))], b""), "path_weighting must be true or false"),
    Case("templates-zero-weights", "a templates file whose weights are all zero",
         lambda w: (["monitor", str(_templates_with(w, "w0", lambda t: t.update(
             weights=[0.0] * 19)))], b""), "weights are all zero"),
    Case("templates-segments-backwards", "a templates file whose segments run backwards",
         lambda w: (["monitor", str(_templates_with(w, "segback", lambda t: t.update(
             segments=t["segments"][::-1])))], b""), "segments run backwards"),
    Case("aggregate-not-scores", "wooedtw aggregate on a folds table",
         lambda w: (["aggregate", str(w / "results" / "squat" / "folds.csv"),
                     str(w / "agg.csv")], None), "not a score table of 'wooedtw score'"),
    Case("table-header-only", "a quaternion table with a header and no rows",
         lambda w: (["ingest", "--format", "table", str(_file(
             w, "tab/h.csv", b"recording,subject,frame,joint,w,x,y,z,segment\n") / "h.csv"),
                     str(w / "ds-h"), "--frame-rate", "100"], None), "a header and no rows"),
    Case("table-repeated-row", "a quaternion table with a row twice",
         lambda w: (["ingest", "--format", "table", str(_file(
             w, "tab/d.csv", b"recording,subject,frame,joint,w,x,y,z,segment\n"
             b"r,s,0,j,1,0,0,0,a\nr,s,0,j,1,0,0,0,a\nr,s,1,j,1,0,0,0,b\n") / "d.csv"),
                     str(w / "ds-d"), "--frame-rate", "100", "--segments", "a", "b"], None),
         "row 3 repeats recording 'r' frame 0"),
    Case("bvh-cut", "a BVH file cut short (5 frames fewer than Frames: says)",
         lambda w: (["info", str(_bvh(w, "cut", lambda t: t[:-5])), "--moves", "--format",
                     "bvh"], None), "15 frames of motion, its header says Frames: 20"),
    Case("bvh-word", "a word among a BVH file's numbers",
         lambda w: (["info", str(_bvh(w, "word", lambda t: t[:-1] + [t[-1].replace(
             "0.000000", "abc", 1)])), "--moves", "--format", "bvh"], None),
         "'abc' is not a number"),
    Case("bvh-extra", "a BVH motion line with two values too many",
         lambda w: (["info", str(_bvh(w, "extra", lambda t: t[:-1] + [t[-1] + " 1 2"])),
                     "--moves", "--format", "bvh"], None), "14 values, its joints have 12"),
    Case("synth-empty-out", "wooedtw synth ''", lambda w: (["synth", ""], None),
         "no name to write to"),
    Case("frame-rate-tiny", "--frame-rate 1e-300",
         lambda w: (["ingest", "--format", "asf-amc", str(_acclaim_with(w, "fr", "")),
                     str(w / "o"), "--frame-rate", "1e-300"], None),
         "--frame-rate: must be 0.1 to 100000"),
    Case("max-gap-negative", "--max-gap -1",
         lambda w: (["ingest", "--format", "asf-amc", str(_acclaim_with(w, "mg", "")),
                     str(w / "o"), "--max-gap", "-1"], None), "--max-gap: must be in [0, "),
    Case("imu-empty-cell", "one empty accelerometer cell (a missing sample)",
         lambda w: _imu_ingest(w, "start,end,label\n0,60,raise\n", blank=True),
         "1 executions", expect="reported"),
]


# own recordings and camera pose: landmarks, labels, tables, options, stream lines -----

PATH_CASES: list[Case] = [
    # label names are folder names, one to one
    Case("label-slash-space", "labels 'a/b' and 'a b' (both would be the folder a_b)",
         lambda w: _lm_ingest(w, "slash", labels=("a/b", "a b")),
         "labels 'a b' and 'a/b' would both be the folder executions/a_b"),
    Case("label-case", "labels 'Squat' and 'squat' (one folder where case is ignored)",
         lambda w: _lm_ingest(w, "case", labels=("Squat", "squat")), "would both be the folder"),
    Case("label-dot", "a label '.' (the executions folder itself)",
         lambda w: _lm_ingest(w, "dot", labels=(".", ".")), "label '.': no letter or digit"),
    Case("label-dotdot", "a label '..'",
         lambda w: _lm_ingest(w, "dotdot", labels=("..", "..")),
         "label '..': no letter or digit"),
    Case("label-nul", "a NUL byte in a label",
         lambda w: _lm_ingest(w, "nul", labels=("sq\x00uat", "sq\x00uat")),
         "holds the control character U+0000"),
    Case("label-japanese", "two labels in Japanese (kept apart, by their own letters)",
         lambda w: _lm_ingest(w, "ja", labels=("スクワット", "ランジ")),
         "スクワット 3, ランジ 3", "reported"),
    # landmark files read whole or refused
    Case("landmarks-npy-complex", "a landmarks .npy of complex numbers",
         lambda w: _lm_file(w, "complex.npy", _pts().astype(np.complex128) * (1 + 1j)),
         "complex.npy: landmarks are complex numbers"),
    Case("landmarks-jsonl-infinity", "Infinity in a landmarks .jsonl",
         lambda w: _lm_file(w, "inf.jsonl", _jsonl(_pts(), {3: "Infinity"})),
         "inf.jsonl: line 4: landmark nose holds a value that is infinite"),
    Case("landmarks-visibility-5", "a visibility of 5.0 (MediaPipe's is in [0, 1])",
         lambda w: _lm_file(w, "vis5.npy", _with_visibility(_pts(), 5.0)),
         "vis5.npy: frame 0: nose has visibility 5"),
    Case("landmarks-visibility-negative", "a visibility of -1 in a .jsonl line",
         lambda w: _lm_file(w, "visneg.jsonl", _jsonl(_with_visibility(_pts(), -1.0))),
         "visneg.jsonl: line 1: landmark nose has visibility -1"),
    Case("landmarks-csv-no-kept-column", "a landmarks CSV without the columns of a kept "
         "landmark (nose)", lambda w: _lm_file(w, "nonose.csv", _csv(_pts(), drop="nose")),
         "no columns of the kept landmark nose"),
    Case("landmarks-nobody-nan", "a recording in which every frame is NaN",
         lambda w: _lm_file(w, "nan.npy", np.full((60, 33, 3), np.nan)),
         "nan.npy: nobody in view in any of its 60 frames"),
    Case("landmarks-nobody-zeros", "a recording in which every frame is zeros",
         lambda w: _lm_file(w, "zeros.npy", np.zeros((60, 33, 3))), "nobody in view"),
    Case("landmarks-nobody-visibility-0", "a recording in which every visibility is 0",
         lambda w: _lm_file(w, "vis0.npy", _with_visibility(_pts(), 0.0, every=True)),
         "vis0.npy: nobody in view"),
    Case("landmarks-nobody-null-lines", "a .jsonl in which every line is null",
         lambda w: _lm_file(w, "null.jsonl", "null\n" * 60), "null.jsonl: nobody in view"),
    Case("landmarks-csv-milliseconds", "a CSV whose time is in milliseconds (0.03 fps as "
         "seconds)", lambda w: _lm_file(w, "ms.csv", _csv(_pts(), time_scale=1000.0)),
         "ms.csv: 'time' steps by 33.3333 per frame"),
    Case("landmarks-jsonl-milliseconds", "a .jsonl whose time is in milliseconds",
         lambda w: _lm_file(w, "ms.jsonl", _jsonl(_pts(), time_scale=1000.0)),
         "(milliseconds: divide by 1000)"),
    Case("landmarks-jsonl-401-digits", "an integer of 401 digits in a landmarks .jsonl",
         lambda w: _lm_file(w, "big.jsonl", _jsonl(_pts(), {2: "1" + "0" * 400})),
         "big.jsonl: line 3: landmark nose holds a number too large for a float"),
    Case("landmarks-symlink-loop", "a symbolic link that loops in a landmarks folder",
         lambda w: _lm_folder(w, "loop", lambda f: os.symlink("x.npy", f / "x.npy")),
         "x.npy: a symbolic link that loops"),
    Case("landmarks-fifo-in-folder", "a FIFO in a landmarks folder",
         lambda w: _lm_folder(w, "fifo", lambda f: os.mkfifo(f / "y.npy")),
         "y.npy: not a regular file (a FIFO"),
    Case("landmarks-npy-fifo", "a FIFO given as the .npy source (a valid input: read it)",
         lambda w: _lm_fifo(w), "3 executions of squat", "reported"),
    Case("landmarks-csv-repeated-column", "a landmarks CSV with a column twice",
         lambda w: _lm_file(w, "twice.csv", _csv(_pts(), twice="nose_x")),
         "column 'nose_x' twice"),
    # stream lines of landmark templates
    Case("stream-null-strict", "a stream line null (nobody in view) under --strict",
         lambda w: _lm_stream(w, b"null"), '"frame": 3', "reported"),
    Case("stream-empty-list-strict", "a stream line [] under --strict",
         lambda w: _lm_stream(w, b"[]"), '"frame": 3', "reported"),
    Case("stream-landmarks-null-strict", 'a stream line {"landmarks": null} under --strict',
         lambda w: _lm_stream(w, b'{"landmarks": null}'), '"frame": 3', "reported"),
    Case("stream-bom-first-comment", "a UTF-8 byte-order mark before a first line that is "
         "a comment, under --strict",
         lambda w: (["monitor", str(w / "t.json"), "--strict"],
                    b"\xef\xbb\xbf# frames of s01\n" + "\n".join(_frames(w, 3)).encode()
                    + b"\n"), '"frame": 2', "reported"),
    Case("stream-bom-first-line", "a UTF-8 byte-order mark before a first frame line, "
         "under --strict", lambda w: (["monitor", str(w / "t.json"), "--strict"],
                                      b"\xef\xbb\xbf" + "\n".join(_frames(w, 3)).encode()
                                      + b"\n"), '"frame": 2', "reported"),
    Case("stream-landmarks-401-digits", "a 401-digit integer on a landmark stream line",
         lambda w: _lm_stream(w, _lm_line(w, "1" + "0" * 400)), "<stdin>: line 4: landmark"),
    Case("stream-landmarks-401-digits-lenient", "the same, not --strict",
         lambda w: _lm_stream(w, _lm_line(w, "1" + "0" * 400), strict=False),
         '"error": "line 4: landmark nose holds a number too large', "reported"),
    Case("count-landmarks-401-digits", "the same to monitor --count",
         lambda w: _lm_stream(w, _lm_line(w, "1" + "0" * 400), count=True),
         "line 4: landmark nose holds a number too large"),
    Case("count-landmarks-401-digits-lenient", "the same to monitor --count, not --strict",
         lambda w: _lm_stream(w, _lm_line(w, "1" + "0" * 400), strict=False, count=True),
         '"error": "line 4: landmark nose holds a number too large', "reported"),
    Case("monitor-jsonl-401-digits", "a landmarks .jsonl with a 401-digit integer replayed "
         "(monitor --format landmarks)", lambda w: _lm_replay(w, False),
         "big.jsonl: line 3: landmark nose holds a number too large for a float"),
    Case("count-jsonl-401-digits", "the same to monitor --count --format landmarks",
         lambda w: _lm_replay(w, True),
         "big.jsonl: line 3: landmark nose holds a number too large for a float"),
    # tables
    Case("annotations-frames-seconds-disagree", "an annotation row whose frames and seconds "
         "are 3 s apart", lambda w: _imu_ingest(
             w, "start,end,start_s,end_s,label\n0,20,0,0.8,raise\n30,50,4.2,5,raise\n"),
         "row 3: start 30 and start_s 4.2 disagree by 3 s"),
    Case("annotations-label-file-for-no-recording", "a folder of label files, one named for "
         "no recording", lambda w: _imu_labels(w), "p9_s9.csv: a label file named for no "
         "recording"),
    Case("annotations-one-frame", "an execution of one frame",
         lambda w: _imu_ingest(w, "start,end,label\n0,20,raise\n30,31,raise\n"),
         "row 3: an execution of one frame (frame 30)"),
    Case("annotations-nul-in-table", "a NUL byte in an annotation table's label",
         lambda w: _imu_ingest(w, "start,end,label\n0,20,ra\x00ise\n"),
         "row 2: label 'ra\\x00ise' holds the control character U+0000"),
    Case("templates-from-recordings-unknown", "templates-from --recordings p0_squats p9_s9 "
         "(the second names nothing)",
         lambda w: (["templates-from", str(_lm_ready(w) / "data"), str(w / "t-rec.json"),
                     "--recordings", "p0_squats", "p9_s9"], None),
         "--recordings: 'p9_s9' names no recording"),
    Case("templates-from-sessions-other-channels", "templates-from --sessions of an ingest "
         "with other channels",
         lambda w: (["templates-from", str(_lm_ready(w) / "data"), str(w / "t-oc.json"),
                     "--recordings", "p0_squats", "--sessions",
                     str(_lm_ready(w, "directions") / "data" / "sessions" / "p1_squats")],
                    None), "p1_squats: a session of 14 channels, the templates have 13"),
    Case("templates-segment-names-string", "a templates file whose segment_names is a string",
         lambda w: (["monitor", str(_templates_with(w, "segnames", lambda t: t.update(
             segment_names="abcde")))], b""), "segment_names must be a list of names"),
    Case("info-segments-backwards", "wooedtw info on a data set whose segments run backwards",
         lambda w: (["info", str(_backwards(w))], None), "segments run backwards at frame"),
    Case("c3d-cut-100-bytes", "a C3D file missing its last 100 bytes",
         lambda w: (["ingest", "--format", "c3d", str(_c3d_cut(w, "100", cut=100)),
                     str(w / "ds-c3d-100")], None), "not whole 512-byte blocks"),
    Case("physio-annotations-header-only", "a physio-imu annotation file of a header only",
         lambda w: (["ingest", "--format", "physio-imu", str(_physio(w)),
                     str(w / "ds-physio-h")], None), "a header and no rows"),
    # options a format never reads, and settings
    Case("physio-frame-rate", "ingest --format physio-imu --exercise 2 --frame-rate 50",
         lambda w: (["ingest", "--format", "physio-imu", str(w / "no-physio"),
                     str(w / "ds-p1"), "--exercise", "2", "--frame-rate", "50"], None),
         "--frame-rate: ingest --format physio-imu --exercise never reads it"),
    Case("physio-subject", "ingest --format physio-imu --exercise 2 --subject s1",
         lambda w: (["ingest", "--format", "physio-imu", str(w / "no-physio"),
                     str(w / "ds-p2"), "--exercise", "2", "--subject", "s1"], None),
         "--subject: ingest --format physio-imu --exercise never reads it"),
    Case("physio-annotations", "ingest --format physio-imu --exercise 2 --annotations t.csv",
         lambda w: (["ingest", "--format", "physio-imu", str(w / "no-physio"),
                     str(w / "ds-p3"), "--exercise", "2", "--annotations",
                     str(w / "t.csv")], None),
         "--annotations: ingest --format physio-imu --exercise never reads it"),
    Case("physio-max-gap-negative", "ingest --format physio-imu --exercise 2 --max-gap -1",
         lambda w: (["ingest", "--format", "physio-imu", str(w / "no-physio"),
                     str(w / "ds-p4"), "--exercise", "2", "--max-gap", "-1"], None),
         "--max-gap: must be in [0, 100000]"),
    Case("units-not-read", "ingest --format landmarks --units cm (no lengths to scale)",
         lambda w: (["ingest", "--format", "landmarks", str(_lm_ready(w) / "videos"),
                     str(w / "ds-units"), "--units", "cm"], None),
         "--units: format landmarks never reads it"),
    Case("count-option-without-format", "monitor --count --option dims=3 on a stream (no "
         "recording to read with it)",
         lambda w: (["monitor", str(_lm_ready(w) / "t.json"), "--count", "--option",
                     "dims=3"], b""), "--option: only with --format"),
    Case("count-dims-3-on-2d", "monitor --count --format landmarks --option dims=3 on 2-D "
         "templates", lambda w: (["monitor", str(_lm_ready(w) / "t.json"),
                                  str(_lm_ready(w) / "videos" / "p1_squats.npy"), "--count",
                                  "--format", "landmarks", "--frame-rate", "30",
                                  "--option", "dims=3"], None),
         "channel nose is frame xyz, the templates' frame xy"),
    Case("repetitions-set-height-true", "repetitions --set height=true",
         lambda w: _repetitions(w, "height=true"), "--set.height: expected a number"),
    Case("repetitions-set-height-abc", "repetitions --set height=abc",
         lambda w: _repetitions(w, "height=abc"), "--set.height: expected a number"),
    Case("repetitions-set-rest-list", "repetitions --set rest=[0.2]",
         lambda w: _repetitions(w, "rest=[0.2]"), "--set.rest: expected a number"),
    Case("repetitions-set-unknown", "repetitions --set nosuch=1",
         lambda w: _repetitions(w, "nosuch=1"), "--set.nosuch: unknown setting (known: "),
    Case("templates-from-onset-grid-alone", "templates-from --onset-grid without --sessions",
         lambda w: (["templates-from", str(_lm_ready(w) / "data"), str(w / "t-og.json"),
                     "--onset-grid", "0.3", "0.5"], None),
         "--onset-grid: only with --sessions"),
    # messages
    Case("representation-other-format", "an IMU setting (--representation) given to the "
         "landmarks format", lambda w: (["ingest", "--format", "landmarks",
                                         str(_lm_ready(w) / "videos"), str(w / "ds-rep"),
                                         "--representation", 'channels=["acc"]'], None),
         "--representation: only with --format imu-table or physio-imu"),
    Case("argparse-unknown-format", "ingest --format nosuch (one line, not the usage)",
         lambda w: (["ingest", "--format", "nosuch", str(w), str(w / "o")], None),
         "--format: invalid choice: 'nosuch'"),
    Case("argparse-set-without-equals", "monitor --set settle_s (no '=')",
         lambda w: (["monitor", str(w / "t.json"), "--set", "settle_s"], b""),
         "--set: expected key=value, got 'settle_s'"),
    Case("argparse-found-templates-word", "ingest --found-templates two",
         lambda w: (["ingest", "--format", "physio-imu", str(w), str(w / "o"), "--exercise",
                     "2", "--found-templates", "two"], None),
         "--found-templates: invalid int value: 'two'"),
    Case("argparse-unknown-command", "wooedtw nosuch (one line, not the usage)",
         lambda w: (["nosuch"], None), "command: invalid choice: 'nosuch'"),
    # a full disk (standard output to /dev/full; a file's own write names the file)
    Case("full-disk-stdout-monitor", "monitor's answers to a full disk (> /dev/full)",
         lambda w: (["monitor", str(w / "t.json"), str(w / "frames.csv")], None),
         "<stdout>: No space left on device", stdout="/dev/full"),
    Case("full-disk-stdout-info", "wooedtw info to a full disk (> /dev/full)",
         lambda w: (["info", str(w / "results" / "squat" / "dataset")], None),
         "<stdout>: No space left on device", stdout="/dev/full"),
    Case("full-disk-stdout-count", "monitor --count --format landmarks to a full disk",
         lambda w: (["monitor", str(_lm_ready(w) / "t.json"),
                     str(_lm_ready(w) / "videos" / "p1_squats.npy"), "--count", "--format",
                     "landmarks", "--frame-rate", "30"], None),
         "<stdout>: No space left on device", stdout="/dev/full"),
]

#: every case
ALL_CASES = CASES + PATH_CASES


def _lm_replay(work: Path, count: bool) -> Command:
    """A landmarks .jsonl whose third line holds a 401-digit integer, replayed."""
    path = work / "lm-big" / "big.jsonl"
    path.parent.mkdir(exist_ok=True)
    path.write_text(_jsonl(_pts(), {2: "1" + "0" * 400}))
    return (["monitor", str(_lm_ready(work) / "t.json"), str(path), "--format", "landmarks",
             "--frame-rate", "30", *(["--count"] if count else [])], None)


def _pts(seed: int = 0, n_reps: int = 2) -> np.ndarray:
    """Landmarks (T, 33, 3) of someone squatting (`tests/test_counter.squat_points`)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_counter import squat_points

    return squat_points(np.random.default_rng(seed), n_reps)[0]


def _with_visibility(pts: np.ndarray, value: float, every: bool = False) -> np.ndarray:
    vis = np.ones(pts.shape[:2] + (1,))
    if every:
        vis[:] = value
    else:
        vis[0, 0] = value
    return np.concatenate([pts, vis], axis=-1)


def _jsonl(pts: np.ndarray, raw: dict | None = None, time_scale: float | None = None) -> str:
    """A line per frame; `raw` puts a text (a JSON number as written) for frame k's nose x."""
    lines = []
    for k, p in enumerate(pts):
        doc = {"landmarks": p.round(2).tolist()}
        if time_scale:
            doc["time"] = k / 30 * time_scale
        text = json.dumps(doc)
        if raw and k in raw:
            text = text.replace(f"[[{float(p[0, 0].round(2))!r}", f"[[{raw[k]}", 1)
        lines.append(text)
    return "\n".join(lines) + "\n"


def _csv(pts: np.ndarray, drop: str = "", twice: str = "", time_scale: float = 1.0) -> str:
    from wooedtw.data.landmarks import MEDIAPIPE

    head = ["time"] + [f"{n}_{a}" for n in MEDIAPIPE if n != drop for a in "xyz"]
    keep = [k for k, n in enumerate(MEDIAPIPE) if n != drop]
    rows = [[f"{k / 30 * time_scale:.4f}"] + [f"{x:.2f}" for x in p[keep].ravel()]
            for k, p in enumerate(pts)]
    if twice:
        at = head.index(twice)
        head.append(twice)
        rows = [r + [r[at]] for r in rows]
    return "\n".join(",".join(r) for r in [head, *rows]) + "\n"


def _lm_file(work: Path, name: str, data) -> Command:
    """`ingest --format landmarks` of one file (an array, or text) with a table of two
    executions."""
    folder = work / f"lmx-{name.replace('.', '-')}"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    if isinstance(data, np.ndarray):
        np.save(path, data)
    else:
        path.write_text(data)
    (folder / "reps.csv").write_text(f"recording,start,end,label\n{path.stem},0,20,x\n")
    return (["ingest", "--format", "landmarks", str(path), str(folder / "out"),
             "--annotations", str(folder / "reps.csv"), "--frame-rate", "30"], None)


def _lm_folder(work: Path, name: str, add: Callable[[Path], None]) -> Command:
    """A folder of one good landmarks file, and what `add` puts beside it."""
    folder = work / f"lmd-{name}"
    if folder.exists():
        import shutil

        shutil.rmtree(folder)
    (folder / "videos").mkdir(parents=True)
    np.save(folder / "videos" / "p0_a.npy", _pts())
    add(folder / "videos")
    (folder / "reps.csv").write_text("recording,start,end,label\np0_a,0,20,x\n")
    return (["ingest", "--format", "landmarks", str(folder / "videos"), str(folder / "out"),
             "--annotations", str(folder / "reps.csv"), "--frame-rate", "30"], None)


def _lm_fifo(work: Path) -> Command:
    """A FIFO named .npy, written by a thread as the reader reads it."""
    import io
    import threading

    folder = work / "lm-fifo"
    if folder.exists():
        import shutil

        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    pts, reps = _squats(0)
    buf = io.BytesIO()
    np.save(buf, pts)
    os.mkfifo(folder / "p0_pipe.npy")

    def write():
        try:
            with open(folder / "p0_pipe.npy", "wb") as fh:
                fh.write(buf.getvalue())
        except OSError:
            pass
    threading.Thread(target=write, daemon=True).start()
    (folder / "reps.csv").write_text("recording,start,end,label\n" + "".join(
        f"p0_pipe,{a},{b},squat\n" for a, b in reps))
    return (["ingest", "--format", "landmarks", str(folder / "p0_pipe.npy"),
             str(folder / "out"), "--annotations", str(folder / "reps.csv"),
             "--frame-rate", "30"], None)


def _squats(seed: int, n_reps: int = 3):
    sys.path.insert(0, str(Path(__file__).parent))
    from test_counter import squat_points

    return squat_points(np.random.default_rng(seed), n_reps)


def _lm_ready(work: Path, representation: str = "positions") -> Path:
    """Landmark videos of two people squatting 3 times, their ingest (`representation`)
    and templates of the first (made once)."""
    import contextlib
    import io

    from wooedtw.cli import main as cli

    root = work / f"lm-{representation}"
    if (root / "ready").exists():
        return root
    (root / "videos").mkdir(parents=True, exist_ok=True)
    rows = []
    for i in range(2):
        pts, reps = _squats(i)
        np.save(root / "videos" / f"p{i}_squats.npy", pts)
        rows += [f"p{i}_squats,{a},{b},squat\n" for a, b in reps]
    (root / "reps.csv").write_text("recording,start,end,label\n" + "".join(rows))
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert cli(["ingest", "--format", "landmarks", str(root / "videos"),
                    str(root / "data"), "--annotations", str(root / "reps.csv"),
                    "--frame-rate", "30", "--option",
                    f"representation={representation}"]) == 0
        assert cli(["templates-from", str(root / "data"), str(root / "t.json"),
                    "--recordings", "p0_squats"]) == 0
    (root / "ready").write_text("")
    return root


def _lm_ingest(work: Path, name: str, labels: tuple[str, str]) -> Command:
    """The landmark videos ingested with a table labelling each person's squats."""
    root = _lm_ready(work)
    rows = []
    for i, label in enumerate(labels):
        _, reps = _squats(i)
        rows += [f"p{i}_squats,{a},{b},{label}\n" for a, b in reps]
    table = root / f"reps-{name}.csv"
    table.write_bytes(("recording,start,end,label\n" + "".join(rows)).encode())
    return (["ingest", "--format", "landmarks", str(root / "videos"),
             str(work / f"lm-out-{name}"), "--annotations", str(table),
             "--frame-rate", "30"], None)


def _lm_line(work: Path, nose_x: str) -> bytes:
    pts = _pts(1)[0].round(2).tolist()
    return json.dumps(pts).replace(f"[[{pts[0][0]!r}", f"[[{nose_x}", 1).encode()


def _lm_stream(work: Path, line: bytes, strict: bool = True, count: bool = False
               ) -> Command:
    """Three landmark lines, then `line`, to the landmark templates' monitor."""
    pts = _pts(1)[:3].round(2)
    body = "".join(json.dumps(p.tolist()) + "\n" for p in pts).encode() + line + b"\n"
    return (["monitor", str(_lm_ready(work) / "t.json"), *(["--strict"] if strict else []),
             *(["--count"] if count else [])], body)


def _imu_labels(work: Path) -> Command:
    """The IMU recording with a folder of label files: its own, and one for no recording."""
    argv, _ = _imu_ingest(work, "start,end,label\n0,60,raise\n")
    folder = _file(work, "imu-labels/rec.csv", b"start,end,label\n0,60,raise\n")
    (folder / "p9_s9.csv").write_text("start,end,label\n0,20,raise\n")
    return argv[:-1] + [str(folder)], None


def _repetitions(work: Path, setting: str) -> Command:
    return (["repetitions", "--format", "asf-amc", str(_acclaim(work)),
             str(_file(work, "seg/s.csv", b"start,end,label\n1,2,a\n") / "s.csv"),
             str(work / "reps.csv"), "--signals",
             str(_file(work, "sig/rule.yaml", b"a: {preset: root height}\n") / "rule.yaml"),
             "--set", setting], None)


def _backwards(work: Path) -> Path:
    """The data set with one recording's segments reversed."""
    def change(action: Path) -> None:
        path = _first_npz(action)
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["segments"] = arrays["segments"][::-1].copy()
        np.savez(path, **arrays)
    return _results_with(work, "back", change) / "squat" / "dataset"


def _physio(work: Path) -> Path:
    """One subject's exercise 2 of the physio-imu layout, its annotation file a header
    only."""
    import shutil

    src = PHYSIO / "s1" / "e2"
    root = work / "physio-h"
    if not root.exists():
        shutil.copytree(src, root / "s1" / "e2")
    (root / "annotations").mkdir(exist_ok=True)
    (root / "annotations" / "annotations_s1_e2_annotations.csv").write_text(
        "start,end,type\n")
    return root


#: the Physical Therapy Exercises Dataset, read in place (one exercise copied)
PHYSIO = UIPRMD.parent / "physio-imu"


def _c3d_cut(work: Path, name: str = "", cut: int | None = None) -> Path:
    """A folder with one C3D file of 200 frames cut to 84 % of its bytes."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_c3d import _leg_raise, _write

    folder = work / f"c3d-cut{name}"
    folder.mkdir(parents=True, exist_ok=True)
    pts, an = _leg_raise(left=False)
    _write(folder / "s1_trial.c3d", pts, an)
    data = (folder / "s1_trial.c3d").read_bytes()
    end = int(len(data) * 0.84) if cut is None else len(data) - cut
    (folder / "s1_trial.c3d").write_bytes(data[:end])
    return folder


def _study(work: Path) -> list[str]:
    res = work / "results" / "squat"
    return [str(res / "dataset"), str(res / "folds.csv")]


def _acclaim_with(work: Path, name: str, line: str = "", asf: tuple[str, str] | None = None
                  ) -> Path:
    """A folder with a CMU-style skeleton (one change `asf`) and a short AMC of it, with
    `line` added to its second frame."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_acclaim import ASF, _raise

    folder = work / f"acclaim-{name}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "13.asf").write_text(ASF.replace(*asf) if asf else ASF)
    lines = _raise("r", n=20).splitlines()
    at = lines.index("2") + 1
    if line:
        lines.insert(at, line)
    (folder / "13_01.amc").write_text("\n".join(lines) + "\n")
    return folder


def _bvh(work: Path, name: str, change) -> Path:
    """A folder with one BVH file of 20 frames, its lines changed by `change`."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_data import _write_bvh

    folder = work / f"bvh-{name}"
    folder.mkdir(parents=True, exist_ok=True)
    _write_bvh(folder / "p1_take.bvh", np.zeros((20, 3, 3)))
    text = (folder / "p1_take.bvh").read_text().splitlines()
    (folder / "p1_take.bvh").write_text("\n".join(change(text)) + "\n")
    return folder


def _imu_ingest(work: Path, table: str, blank: bool = False) -> Command:
    """An IMU table of 120 samples at 25 Hz (with `blank`, one empty accelerometer cell)
    and the annotation table `table`."""
    rec = "time," + ",".join(f"w_{t}_{a}" for t in ("acc", "gyr") for a in "xyz") + "\n"
    rec += "".join(f"{k / 25:.2f},{'' if blank and k == 30 else 0},0,9.8,0,0,0\n"
                   for k in range(120))
    folder = _file(work, "imu/rec.csv", rec.encode())
    ann = _file(work, "imu/ann.csv", table.encode()) / "ann.csv"
    return (["ingest", "--format", "imu-table", str(folder / "rec.csv"),
             str(work / "out-imu"), "--annotations", str(ann)], None)


def _file(work: Path, rel: str, data: bytes) -> Path:
    """`work/rel` with `data`; returns its folder."""
    path = work / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path.parent


def _acclaim(work: Path) -> Path:
    """A folder with one AMC and an ASF whose bone length is a word."""
    asf = (":units\n  length 0.45\n:bonedata\n  begin\n    name lfemur\n"
           "    direction 0 -1 0\n    length nine\n    axis 0 0 0 XYZ\n  end\n"
           ":hierarchy\n  begin\n    root lfemur\n  end\n")
    folder = _file(work, "cmu/86.asf", asf.encode())
    (folder / "86_01.amc").write_text(":DEGREES\n1\nroot 0 0 0 0 0 0\n")
    return folder


def _edit_json(path: Path, **changes) -> None:
    doc = json.loads(path.read_text())
    doc.update(changes)
    path.write_text(json.dumps(doc))


def _truncated_copy(src: Path, dst: Path) -> Path:
    data = src.read_bytes()
    dst.write_bytes(data[: len(data) // 2])
    return dst


@dataclass(frozen=True)
class Outcome:
    code: int | None
    stderr: str
    seconds: float
    stdout: str = ""

    def describe(self, case: Case) -> str:
        lines = [x for x in self.stderr.strip().splitlines() if x.strip()]
        if self.code is None:
            return f"still running after {self.seconds:.0f} s"
        if "Traceback (most recent call last)" in self.stderr:
            last = lines[-1] if lines else ""
            return f"traceback, exit {self.code}: `{last.split(':')[0][:60]}`"
        if self.code == 0:
            said = [x for x in lines if case is not None and case.names in x]
            if case is not None and case.expect == "reported" and case.names in self.stdout:
                said = [next(x for x in self.stdout.splitlines() if case.names in x)]
            return f"exit 0: `{said[0][:90]}`" if said else "exit 0, nothing said"
        one = lines[0] if lines else ""
        more = f" (+{len(lines) - 1} lines)" if len(lines) > 1 else ""
        return f"exit {self.code}: `{one[:90]}`{more}"

    def ok(self, case: Case) -> bool:
        lines = [x for x in self.stderr.strip().splitlines() if x.strip()]
        if case.expect == "reported":
            return (self.code == 0 and "Traceback" not in self.stderr
                    and (case.names in self.stderr or case.names in self.stdout))
        return (self.code == 2 and len(lines) == 1 and lines[0].startswith("error:")
                and case.names in lines[0])


def run_case(case: Case, work: Path, timeout: float = 60.0, env=None) -> Outcome:
    argv, stdin = case.make(work)
    t0 = time.monotonic()
    sink = open(case.stdout, "wb") if case.stdout else subprocess.PIPE  # noqa: SIM115
    try:
        proc = subprocess.Popen([sys.executable, "-m", "wooedtw", *argv],
                                stdin=subprocess.PIPE, stdout=sink, stderr=subprocess.PIPE,
                                env=env, cwd=work)
        try:
            out, err = proc.communicate(stdin or b"", timeout=timeout)
            return Outcome(proc.returncode, err.decode(errors="replace"),
                           time.monotonic() - t0, (out or b"").decode(errors="replace"))
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
            return Outcome(None, err.decode(errors="replace"), time.monotonic() - t0)
    finally:
        if case.stdout:
            sink.close()


def hear_ctrl_c() -> None:
    """In the child, before exec: Ctrl-C as a terminal sends it. A run started in the
    background of a non-interactive shell (nohup ... &) inherits SIGINT ignored, and the
    child would never hear it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt_outcome(work: Path, env=None) -> Outcome:
    """Ctrl-C while the monitor waits on standard input (after it answered 3 frames)."""
    proc = subprocess.Popen([sys.executable, "-m", "wooedtw", "monitor", str(work / "t.json")],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env, cwd=work,
                            preexec_fn=hear_ctrl_c)
    proc.stdin.write(("\n".join(_frames(work, 3)) + "\n").encode())
    proc.stdin.flush()
    t0 = time.monotonic()
    for _ in range(3):  # the frames' answers: it is now waiting for the next line
        proc.stdout.readline()
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=90)
    except subprocess.TimeoutExpired:
        proc.kill()
    err = proc.stderr.read().decode(errors="replace")
    proc.stdin.close()
    return Outcome(proc.poll(), err, time.monotonic() - t0)


def main(argv: list[str]) -> int:
    import argparse

    p = argparse.ArgumentParser()
    p.add_argument("work", type=Path)
    p.add_argument("--only", nargs="*")
    p.add_argument("--timeout", type=float, default=60)
    p.add_argument("--templates-v1", action="store_true",
                   help="rewrite the templates file as version 1 (for an older wooedtw)")
    p.add_argument("--code", type=Path, default=None,
                   help="run the commands with the wooedtw of this src folder (the inputs "
                        "are made with this checkout's): the before column")
    args = p.parse_args(argv)
    work = build_work(args.work.resolve())
    if args.templates_v1:
        doc = json.loads((work / "t.json").read_text())
        for key in ("monitor", "onset_grid", "made_from"):
            doc.pop(key, None)
        doc["version"] = 1
        (work / "t.json").write_text(json.dumps(doc))
    env = dict(os.environ)
    if args.code is not None:
        env["PYTHONPATH"] = str(args.code.resolve())
    print("| case | what | outcome | |")
    print("|---|---|---|---|")
    for case in ALL_CASES:
        if args.only and case.name not in args.only:
            continue
        out = run_case(case, work, args.timeout, env)
        print(f"| {case.name} | {case.what} | {out.describe(case)} | "
              f"{'ok' if out.ok(case) else 'FAIL'} |", flush=True)
    if not args.only or "monitor-ctrl-c" in args.only:
        out = interrupt_outcome(work, env)
        print(f"| monitor-ctrl-c | Ctrl-C while waiting on standard input | "
              f"{out.describe(None)} | {'ok' if out.code == 130 else 'FAIL'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
