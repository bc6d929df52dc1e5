"""Bad input never ends in a traceback (issue 24): each case of ``tests/bad_inputs.py``
refused with one line naming the file, line or argument (or run with the bad part marked),
generated inputs for the stream parser, the templates file, the data set loader and the
settings parsers, outputs with the user's umask, Ctrl-C and internal errors."""

from __future__ import annotations

import io
import json
import os
import shutil
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).parent))
import bad_inputs  # noqa: E402

from wooedtw.cli import main as cli  # noqa: E402

GENERATED = settings(max_examples=60, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture,
                                            HealthCheck.too_slow])


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return bad_inputs.build_work(tmp_path_factory.mktemp("bad-work"))


def _run(argv, stdin: bytes | None, monkeypatch, capsys):
    stream = io.TextIOWrapper(io.BytesIO(stdin or b""), encoding="utf-8")
    monkeypatch.setattr(sys, "stdin", stream)
    capsys.readouterr()
    code = cli(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("case", bad_inputs.CASES, ids=[c.name for c in bad_inputs.CASES])
def test_each_bad_input_is_one_line_or_marked(case, work, monkeypatch, capsys):
    if case.name.startswith("ingest") and not (bad_inputs.UIPRMD / "vicon").is_dir():
        pytest.skip(f"UI-PRMD data not found at {bad_inputs.UIPRMD}")
    argv, stdin = case.make(work)
    code, out, err = _run(argv, stdin, monkeypatch, capsys)
    lines = [x for x in err.splitlines() if x.strip()]
    if case.expect == "reported":
        assert code == 0, err
        assert case.names in err or case.names in out
    else:
        assert code == 2, err
        assert len(lines) == 1 and lines[0].startswith("error: "), err
        assert case.names in lines[0]


def test_ctrl_c_while_waiting_on_input_is_one_line(work):
    out = bad_inputs.interrupt_outcome(work)
    assert out.code == 130
    assert out.stderr.strip() == "interrupted"


def test_an_internal_error_is_one_line_saying_it_is_a_bug(monkeypatch, capsys, tmp_path):
    import wooedtw.cli as cli_mod

    def broken(args):
        raise RuntimeError("something\nwe did not expect")

    monkeypatch.setattr(cli_mod, "_folds", broken)
    monkeypatch.delenv(cli_mod.TRACEBACK, raising=False)
    assert cli(["folds", str(tmp_path), str(tmp_path / "f.csv")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error in 'wooedtw folds'" in err[0]
    assert "RuntimeError: something we did not expect" in err[0]
    assert "this is a bug" in err[0] and "WOOEDTW_TRACEBACK=1" in err[0]
    monkeypatch.setenv(cli_mod.TRACEBACK, "1")
    with pytest.raises(RuntimeError):
        cli(["folds", str(tmp_path), str(tmp_path / "f.csv")])


# the stream parser -------------------------------------------------------------------

@pytest.fixture(scope="module")
def monitor(work):
    from wooedtw.live.templates_file import TemplateSet

    return TemplateSet.load(work / "t.json")


def _json_values():
    leaves = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                       st.text(max_size=5))
    return st.recursive(leaves, lambda inner: st.one_of(
        st.lists(inner, max_size=8), st.dictionaries(
            st.sampled_from(["frame", "x", "vectors"]), inner, max_size=2)), max_leaves=40)


def _lines():
    return st.one_of(
        st.binary(max_size=200),
        st.text(max_size=200).map(str.encode),
        _json_values().map(lambda v: json.dumps(v).encode()),
        st.lists(st.one_of(st.floats(), st.integers(-10**400, 10**400)),
                 min_size=70, max_size=80).map(lambda v: ",".join(map(str, v)).encode()),
        st.lists(st.integers(-10**400, 10**400), min_size=76, max_size=76).map(
            lambda v: json.dumps(v).encode()),
        st.integers(1, 3000).map(lambda n: b"[" * n + b"]" * n),
    )


@GENERATED
@given(lines=st.lists(_lines(), min_size=1, max_size=6), strict=st.booleans())
def test_any_input_lines_are_frames_missing_frames_or_one_stream_error(monitor, lines,
                                                                       strict):
    """Whatever the lines hold: no exception but StreamError (under strict), and every
    line that is not blank or a comment is one output frame (missing if unusable)."""
    from wooedtw.live.stream import StreamError, run_stream

    mon = monitor.monitor()
    out = io.StringIO()
    payload = [ln.replace(b"\n", b" ").replace(b"\r", b" ") + b"\n" for ln in lines]
    # a byte-order mark opens the stream (the first line): what follows it is the line
    text = [payload[0].removeprefix(b"\xef\xbb\xbf"), *payload[1:]]
    counted = sum(1 for ln in text if ln.strip() and not ln.lstrip().startswith(b"#"))
    try:
        n = run_stream(mon, payload, out, strict=strict, source="gen")
    except StreamError as exc:
        assert strict and str(exc).startswith("gen: line ")
        return
    assert n == counted
    frames = [json.loads(x) for x in out.getvalue().splitlines() if '"frame"' in x]
    assert len([f for f in frames if "event" not in f]) == counted


@GENERATED
@given(data=st.binary(max_size=300))
def test_parse_frame_raises_only_value_error(monitor, data):
    from wooedtw.live.stream import parse_frame

    for line in (data, data.decode("utf-8", errors="replace")):
        try:
            frame = parse_frame(line, 19, 7)
        except ValueError as exc:
            assert str(exc).startswith("line 7: ")
        else:
            assert frame.shape == (19, 4)


# the templates file ------------------------------------------------------------------

FIELDS = ["frame_rate", "cost_scale", "segments", "weights", "reference", "rest",
          "segment_names", "onset_factor", "path_weighting", "action", "mirror",
          "turning", "channels"]


@GENERATED
@given(field=st.sampled_from(FIELDS), value=_json_values())
def test_a_mutated_templates_file_is_refused_with_its_name_or_runs(work, field, value,
                                                                   tmp_path_factory):
    from wooedtw.live.templates_file import TemplateSet

    doc = json.loads((work / "t.json").read_text())
    doc["templates"][0][field] = value
    path = tmp_path_factory.mktemp("mut") / "t.json"
    path.write_text(json.dumps(doc))
    try:
        mon = TemplateSet.load(path).monitor()
    except ValueError as exc:
        assert str(exc).startswith(str(path)), exc
        return
    frames = np.load(next((work / "results" / "squat" / "dataset" / "recordings").glob(
        "*.npz")))["rotations"][:30]
    for f in frames:  # it loaded, so it must run
        mon.push(f)


# the data set loader -----------------------------------------------------------------

@pytest.fixture(scope="module")
def small_dataset(work):
    return work / "results" / "squat" / "dataset"


@GENERATED
@given(which=st.sampled_from(["dataset.json", "manifest.csv", "npz"]),
       cut=st.floats(0, 1), flip=st.integers(0, 10**6), mode=st.sampled_from(
           ["truncate", "flip", "garbage"]))
def test_a_truncated_or_mutated_data_set_is_refused_with_its_file(small_dataset, which, cut,
                                                                  flip, mode,
                                                                  tmp_path_factory):
    from wooedtw.data.recording import load

    folder = tmp_path_factory.mktemp("ds") / "dataset"
    shutil.copytree(small_dataset, folder)
    target = (next((folder / "recordings").glob("*.npz")) if which == "npz"
              else folder / which)
    data = bytearray(target.read_bytes())
    if mode == "truncate":
        data = data[: int(len(data) * cut)]
    elif mode == "flip" and data:
        data[flip % len(data)] ^= 0xFF
    else:
        data = bytearray(os.urandom(1 + flip % 64))
    target.write_bytes(bytes(data))
    try:
        ds = load(folder)
    except ValueError as exc:
        assert str(folder) in str(exc), exc
        return
    assert len(ds) > 0  # read back: then it passed every check of a data set


# the settings parsers ----------------------------------------------------------------

def _settings_classes():
    from wooedtw.data.imu import ImuRepresentation
    from wooedtw.data.sessions import SessionConfig
    from wooedtw.data.synth import SquatConfig
    from wooedtw.fitting.weights import CMAConfig
    from wooedtw.live.monitor import MonitorConfig

    return [MonitorConfig, SessionConfig, SquatConfig, CMAConfig, ImuRepresentation]


@GENERATED
@given(data=st.data())
def test_settings_refuse_bad_values_by_key_path(data):
    cls = data.draw(st.sampled_from(_settings_classes()))
    key = data.draw(st.sampled_from([f.name for f in fields(cls)] + ["nosuch"]))
    value = data.draw(_json_values())
    try:
        cfg = cls.from_dict({key: value}, "--set")
    except ValueError as exc:
        assert str(exc).startswith(f"--set.{key}") or str(exc).startswith("--set:"), exc
        return
    assert isinstance(cfg, cls)


# outputs others can read -------------------------------------------------------------

@pytest.mark.parametrize("umask, file_mode, folder_mode",
                         [(0o022, 0o644, 0o755), (0o077, 0o600, 0o700),
                          (0o002, 0o664, 0o775)])
def test_outputs_have_the_users_umask(tmp_path, umask, file_mode, folder_mode):
    from wooedtw.data import synth
    from wooedtw.data.files import atomic_write_text
    from wooedtw.data.recording import save

    old = os.umask(umask)
    try:
        atomic_write_text(tmp_path / "a.json", "{}")
        save(synth.generate(synth.SquatConfig(n_subjects=2, n_recordings=2, seed=1)),
             tmp_path / "ds")
    finally:
        os.umask(old)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == file_mode
    assert (tmp_path / "ds").stat().st_mode & 0o777 == folder_mode
    assert (tmp_path / "ds" / "recordings").stat().st_mode & 0o777 == folder_mode
    for f in [tmp_path / "ds" / "dataset.json",
              *(tmp_path / "ds" / "recordings").glob("*.npz")]:
        assert f.stat().st_mode & 0o777 == file_mode, f
    assert not list(tmp_path.glob(".*"))  # no temporary left behind


# segment truth from real recordings --------------------------------------------------

def test_a_recording_that_starts_mid_movement_says_so():
    from wooedtw.data.segmenting import PhaseRule, SegmentationError, phases_from_signal

    t = np.linspace(0, 1, 200)
    height = 900 - 300 * np.sin(np.pi * t) ** 2  # a squat: stand, down, up (bottom: 100)
    with pytest.raises(SegmentationError, match="already moving at its first frame"):
        phases_from_signal(height[95:], 100.0, PhaseRule(), "rec.txt", "drop", 30.0)
    with pytest.raises(SegmentationError, match="drops only"):  # one that does not move
        phases_from_signal(np.full(200, 900.0) + np.sin(t), 100.0, PhaseRule(), "rec.txt",
                           "drop", 30.0)
    assert phases_from_signal(height, 100.0, PhaseRule(), "rec.txt", "drop", 30.0).max() == 4


@pytest.mark.skipif(not (bad_inputs.UIPRMD / "vicon").is_dir(),
                    reason=f"UI-PRMD data not found at {bad_inputs.UIPRMD}")
def test_direction_auto_is_reported(tmp_path):
    from dataclasses import replace

    from wooedtw.data.readers.uiprmd import UIPRMDOptions, read_uiprmd
    from wooedtw.data.segmenting import SegmentSignal

    root = bad_inputs._uiprmd_copy(tmp_path, "auto")
    said = []
    sig = replace(SegmentSignal.preset("pelvis"), direction="auto")
    read_uiprmd(root, UIPRMDOptions(signal=sig), report=said.append)
    assert any("direction auto chose drops" in s for s in said), said


def test_a_rules_internal_error_is_one_line_with_the_traceback_in_its_log(tmp_path, capsys):
    """A bug inside a rule's stage: one line on the console naming the rule, the error
    and where it broke; the whole traceback in the rule's log; exit code 1 (bad input:
    the one line, exit 2)."""
    from wooedtw.study.rule_log import log_to

    log = tmp_path / "logs" / "x.log"
    with pytest.raises(SystemExit) as ended:
        with log_to(log, "score"):
            {}["missing key"]  # noqa: B018  (the bug)
    assert ended.value.code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: internal error in rule score (KeyError")
    assert "test_bad_input.py:" in err[0] and str(log) in err[0]
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "missing key" in text
    with pytest.raises(SystemExit) as ended:
        with log_to(log, "score"):
            raise ValueError("a.csv: row 3: not a number")
    assert ended.value.code == 2
    assert capsys.readouterr().err.strip() == "error: a.csv: row 3: not a number"


def test_ctrl_c_in_a_commands_first_second_is_one_line(tmp_path):
    """`import wooedtw` loads no numba: Ctrl-C while a command still imports its kernels
    is 'interrupted', exit 130, no traceback."""
    import signal
    import subprocess
    import time

    proc = subprocess.Popen([sys.executable, "-m", "wooedtw", "bench", "--quick"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
                            preexec_fn=bad_inputs.hear_ctrl_c)
    time.sleep(0.4)  # inside the command: numba and the kernels are being loaded
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    lines = [x for x in err.decode().splitlines() if x.strip()]
    assert proc.returncode == 130 and lines[-1] == "interrupted", err.decode()[-500:]
    assert not any("Traceback" in x for x in lines)
