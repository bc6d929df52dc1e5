"""The bad inputs of issue 24, as a user or a capture program really produces them: one
place that builds each one, so the regression tests (``tests/test_bad_input.py``) and the
before/after table of ``docs/bad-input.md`` try exactly the same inputs.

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
                     str(w / "out-manifest"), "--annotations", str(w / "x.csv")], None),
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


def _c3d_cut(work: Path) -> Path:
    """A folder with one C3D file of 200 frames cut to 84 % of its bytes."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_c3d import _leg_raise, _write

    folder = work / "c3d-cut"
    folder.mkdir(parents=True, exist_ok=True)
    pts, an = _leg_raise(left=False)
    _write(folder / "s1_trial.c3d", pts, an)
    data = (folder / "s1_trial.c3d").read_bytes()
    (folder / "s1_trial.c3d").write_bytes(data[: int(len(data) * 0.84)])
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
    proc = subprocess.Popen([sys.executable, "-m", "wooedtw", *argv], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            cwd=work)
    try:
        out, err = proc.communicate(stdin or b"", timeout=timeout)
        return Outcome(proc.returncode, err.decode(errors="replace"), time.monotonic() - t0,
                       out.decode(errors="replace"))
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        return Outcome(None, err.decode(errors="replace"), time.monotonic() - t0)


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
    for case in CASES:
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
