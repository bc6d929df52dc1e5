"""`wooedtw monitor`: frames in (a file or standard input), one JSON line per frame and
per event out, flushed as it goes, so it can sit in a pipe behind any capture software.

Input: one frame per line, K x 4 quaternion components (w, x, y, z per joint, joints in
the templates file's order), as comma-separated numbers or as a JSON line (a flat list, a
list of K lists of 4, or an object with key "frame" holding either). Blank lines and lines
starting with '#' are skipped. A joint given as NaN or a zero-length quaternion (occlusion,
a lost marker) is held at its last good value and named in the frame's line
(`missing_joints`); a line without any usable joint, or with the wrong number of values,
is a missing frame; so is a line that is not UTF-8 text, holds a number too large for a
float (or beyond 1e6, which no quaternion component is) or JSON nested too deeply to
read. With `strict`, any of these stops the run with the line number.

Channels that are not rotations (the templates' vector channels: a root or marker
position, an inertial unit's triads, `wooedtw.data.channels`) may come as they are
measured, by name, next to the rotations: ``{"frame": [...], "vectors": {"root": [x, y,
z]}}``, where "frame" then holds the rotation channels only (in order) and every vector
channel's raw 3 values are lifted by its scale; a vector channel left out of "vectors" (or
null) is a missing joint. Without "vectors", a line holds all K channels as 4-vectors.

Templates of camera pose landmarks (`wooedtw.data.landmarks`) take what a pose estimator
writes per frame: a JSON list of the 33 MediaPipe landmarks ``[x, y, z]`` (or with a
visibility), or ``{"landmarks": ...}`` (that list, or name -> point); ``null``, ``[]`` or
``{"landmarks": null}`` when nobody is in view (a missing frame, also under `strict`: it
is what a pose estimator says, not a bad line; so is a landmark it did not find). Each
frame is normalised and turned into the templates' channels as the ``landmarks`` reader
does.

A UTF-8 byte-order mark opening the first line (a file saved by an editor that writes one)
is skipped, before a comment too; anywhere else it is a bad line.
"""

from __future__ import annotations

import json
import math
import re
import sys

import numpy as np

from .._checks import MIN_NORM
from ..data.channels import Channel, lift
from ..data.landmarks import channel_values, is_landmark_channels
from ..data.readers.landmarks import landmark_line


class StreamError(ValueError):
    """A bad input line under --strict (the CLI exits with code 2)."""


#: the longest line read as a frame (a frame of 100 joints as JSON is about 10 kB)
MAX_LINE = 1 << 20
#: larger components are no quaternion's, even unnormalised (their squares overflow)
MAX_COMPONENT = 1e6


def _text(line, lineno: int) -> str:
    if isinstance(line, bytes | bytearray):
        try:
            return line.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ValueError(f"line {lineno}: not UTF-8 text (byte {exc.start + 1})") from None
    return line


#: a number as text: what a CSV cell may hold (not Python's 1_0, which float() reads as 10)
_NUMBER = re.compile(r"^\s*[+-]?((\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?|nan|inf|infinity)\s*$",
                     re.IGNORECASE)


def _plain(doc, lineno: int, what: str, depth: int = 0) -> None:
    """Raise ValueError unless `doc` is a number, null (missing) or nested lists of them:
    a JSON true, false or "1" is no quaternion component."""
    if isinstance(doc, bool) or isinstance(doc, str | dict):
        raise ValueError(f"line {lineno}: {what} holds {json.dumps(doc)[:40]}, not a number")
    if isinstance(doc, list):
        if depth > 3:
            raise ValueError(f"line {lineno}: {what} is nested too deeply")
        for x in doc:
            _plain(x, lineno, what, depth + 1)
    elif doc is not None and not isinstance(doc, int | float):
        raise ValueError(f"line {lineno}: {what} is not a list of numbers")


def _numbers(doc, lineno: int, what: str = "the frame") -> np.ndarray:
    _plain(doc, lineno, what)
    try:
        return np.asarray(doc, dtype=np.float64).ravel()
    except OverflowError:
        raise ValueError(f"line {lineno}: a number too large for a float") from None
    except (TypeError, ValueError, RecursionError):
        raise ValueError(f"line {lineno}: {what} is not a list of numbers") from None


def _with_vectors(doc: dict, channels, lineno: int) -> np.ndarray:
    """The K x 4 values of a line with named raw vectors (see the module docstring)."""
    vectors = doc.get("vectors")
    if not isinstance(vectors, dict):
        raise ValueError(f"line {lineno}: vectors must be an object of channel name -> "
                         "[x, y, z]")
    kinds = [c.kind != "rotation" for c in channels]
    named = {c.name: k for k, c in enumerate(channels) if kinds[k]}
    unknown = [n for n in vectors if n not in named]
    if unknown:
        raise ValueError(f"line {lineno}: {unknown[0]!r} is no vector channel of the "
                         f"templates ({', '.join(named) or 'they have none'})")
    rot = _numbers(doc.get("frame", []), lineno)
    n_rot = len(channels) - len(named)
    if rot.size != 4 * n_rot:
        raise ValueError(f"line {lineno}: {rot.size} rotation values, expected {4 * n_rot} "
                         f"({n_rot} rotation channels x 4) next to the vectors")
    out = np.full((len(channels), 4), np.nan)
    out[[k for k, v in enumerate(kinds) if not v]] = rot.reshape(n_rot, 4)
    for name, value in vectors.items():
        if value is None:
            continue
        v = _numbers(value, lineno, f"vector {name!r}")
        if v.size != 3:
            raise ValueError(f"line {lineno}: vector {name!r} has {v.size} values, not 3")
        if (np.abs(v[np.isfinite(v)]) > 1e12).any():
            raise ValueError(f"line {lineno}: vector {name!r} holds a value beyond 1e12")
        out[named[name]] = lift(v, channels[named[name]].scale)
    return out


def _landmarks(doc, channels, lineno: int) -> np.ndarray:
    """The K x 4 values of a line of camera pose landmarks (templates of landmark
    channels): nobody in view is a frame of missing channels."""
    points = landmark_line(doc, f"line {lineno}")
    if points is None:
        return np.full((len(channels), 4), np.nan)
    return channel_values(points[None], channels)[0]


def parse_frame(line: str | bytes, n_joints: int, lineno: int,
                channels: tuple[Channel, ...] = ()) -> np.ndarray:
    """One input line (text or bytes) as a (K, 4) frame; ValueError says what is wrong
    with it, and no other exception comes out whatever the line holds. `channels` (the
    templates') lets a JSON line name raw vectors (see the module docstring)."""
    text = _text(line, lineno).strip()
    if text.startswith("\ufeff"):  # a text file saved with a byte-order mark
        if lineno != 1:
            raise ValueError(f"line {lineno}: starts with a byte-order mark (U+FEFF), which "
                             "belongs only at a file's start")
        text = text[1:].strip()
    if len(text) > MAX_LINE:
        raise ValueError(f"line {lineno}: {len(text)} characters, longer than a frame can be")
    landmarks = is_landmark_channels(channels)
    if landmarks and text == "null":  # nobody in view
        return np.full((len(channels), 4), np.nan)
    if text.startswith(("[", "{")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"line {lineno}: not valid JSON ({exc.msg})") from None
        except RecursionError:
            raise ValueError(f"line {lineno}: JSON nested too deeply") from None
        if landmarks and (isinstance(doc, list) or (
                isinstance(doc, dict) and "landmarks" in doc)):
            return _landmarks(doc, channels, lineno)
        if isinstance(doc, dict) and "vectors" in doc:
            if len(channels) != n_joints:
                raise ValueError(f"line {lineno}: vectors by name need the templates' "
                                 "channels")
            return _with_vectors(doc, channels, lineno)
        if isinstance(doc, dict):
            doc = doc.get("frame")
        values = _numbers(doc, lineno)
    else:
        cells = text.split(",")
        bad = next((c for c in cells if not _NUMBER.match(c)), None)
        if bad is not None:
            raise ValueError(f"line {lineno}: {bad.strip()[:20]!r} is not a number "
                             "(comma-separated numbers)")
        try:
            values = np.array([float(x) for x in cells])
        except OverflowError:  # (float() of text does not overflow; kept for safety)
            raise ValueError(f"line {lineno}: a number too large for a float") from None
    if values.size != 4 * n_joints:
        raise ValueError(f"line {lineno}: {values.size} values, expected {4 * n_joints} "
                         f"({n_joints} joints x 4)")
    if (np.abs(values) > MAX_COMPONENT).any():  # inf stays: it is a lost joint, as NaN
        big = values[np.abs(values) > MAX_COMPONENT]
        if np.isfinite(big).any():
            raise ValueError(f"line {lineno}: a value of {big[np.isfinite(big)][0]:.3g} is no "
                             "quaternion component")
    return values.reshape(n_joints, 4)


def _unusable(frame: np.ndarray, lineno: int, joint_names) -> str | None:
    """Why a parsed frame has a joint without a rotation (--strict stops there)."""
    lost = ~np.isfinite(frame).all(axis=1)
    if lost.any():
        # name the joint: a lost joint is valid input without --strict (held at its last
        # value), so the reader needs to know which one the line lacks
        return (f"line {lineno}: NaN or infinite value of {joint_names[int(np.argmax(lost))]}"
                " (a lost joint; without --strict it is held at its last good value)")
    short = np.sqrt(np.einsum("kc,kc->k", frame, frame)) < MIN_NORM
    if short.any():
        return f"line {lineno}: zero-length quaternion of {joint_names[int(np.argmax(short))]}"
    return None


def _clean(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def run_stream(monitor, lines, out=None, strict: bool = False, source: str = "") -> int:
    """Feed input lines (text or bytes) through `monitor`, writing JSON lines to `out`;
    returns the number of frames read. Under `strict`, the first bad line raises
    `StreamError` naming `source` (a file name) and the line."""
    out = out or sys.stdout
    where = f"{source}: " if source else ""
    # a landmark frame's NaN is nobody (or a landmark) not in view: no bad line
    landmarks = is_landmark_channels(getattr(monitor, "channels", ()))
    n = 0
    for lineno, line in enumerate(lines, start=1):
        binary = isinstance(line, bytes | bytearray)
        if lineno == 1:  # a file's byte-order mark, before a comment too
            line = line.removeprefix(b"\xef\xbb\xbf" if binary else "\ufeff")
        comment = b"#" if binary else "#"
        if not line.strip() or line.lstrip().startswith(comment):
            continue
        try:
            frame = parse_frame(line, monitor.n_joints, lineno,
                                getattr(monitor, "channels", ()))
        except ValueError as exc:
            if strict:
                raise StreamError(f"{where}{exc}") from None
            res = monitor.push(np.full((monitor.n_joints, 4), np.nan))
            d = res.as_dict()
            d["error"] = str(exc)
            out.write(json.dumps(d) + "\n")
            out.flush()
            n += 1
            continue
        why = _unusable(frame, lineno, monitor.joint_names) if strict and not landmarks \
            else None
        if why:
            raise StreamError(f"{where}{why}")
        res = monitor.push(frame)
        out.write(json.dumps(_clean(res.as_dict())) + "\n")
        for ev in (res.event, getattr(res, "rejected", None)):  # (a line "rejected")
            if ev is not None:
                out.write(json.dumps(_clean(ev.as_dict())) + "\n")
        out.flush()
        n += 1
    # the input has ended: the repetition in progress is reported (its "complete" false
    # if it had not got near its template's end), as `Monitor.finish` does
    last = monitor.finish() if hasattr(monitor, "finish") else None
    if last is not None:
        out.write(json.dumps(_clean(last.as_dict())) + "\n")
        out.flush()
    return n


def replay(monitor, frames: np.ndarray, recording: str = "", out=None) -> int:
    """A whole recording's frames (T, K, 4; NaN where not measured) through a reset
    monitor, written as `run_stream` writes a stream (each line with ``recording`` where
    named), ending with the repetition in progress. Returns the number of frames."""
    out = out or sys.stdout
    monitor.reset()
    extra = {"recording": recording} if recording else {}
    for f in frames:
        res = monitor.push(f)
        out.write(json.dumps({**extra, **_clean(res.as_dict())}) + "\n")
        for ev in (res.event, getattr(res, "rejected", None)):
            if ev is not None:
                out.write(json.dumps({**extra, **_clean(ev.as_dict())}) + "\n")
    last = monitor.finish()
    if last is not None:
        out.write(json.dumps({**extra, **_clean(last.as_dict())}) + "\n")
    out.flush()
    return len(frames)
