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
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .._checks import MIN_NORM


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


def parse_frame(line: str | bytes, n_joints: int, lineno: int) -> np.ndarray:
    """One input line (text or bytes) as a (K, 4) frame; ValueError says what is wrong
    with it, and no other exception comes out whatever the line holds."""
    text = _text(line, lineno).strip()
    if len(text) > MAX_LINE:
        raise ValueError(f"line {lineno}: {len(text)} characters, longer than a frame can be")
    if text.startswith(("[", "{")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"line {lineno}: not valid JSON ({exc.msg})") from None
        except RecursionError:
            raise ValueError(f"line {lineno}: JSON nested too deeply") from None
        if isinstance(doc, dict):
            doc = doc.get("frame")
        try:
            values = np.asarray(doc, dtype=np.float64).ravel()
        except OverflowError:
            raise ValueError(f"line {lineno}: a number too large for a float") from None
        except (TypeError, ValueError, RecursionError):
            raise ValueError(f"line {lineno}: the frame is not a list of numbers") from None
    else:
        try:
            values = np.array([float(x) for x in text.split(",")])
        except ValueError:
            raise ValueError(f"line {lineno}: not comma-separated numbers") from None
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
    if not np.isfinite(frame).all():
        return f"line {lineno}: NaN or infinite value"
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
    n = 0
    for lineno, line in enumerate(lines, start=1):
        comment = b"#" if isinstance(line, bytes | bytearray) else "#"
        if not line.strip() or line.lstrip().startswith(comment):
            continue
        try:
            frame = parse_frame(line, monitor.n_joints, lineno)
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
        why = _unusable(frame, lineno, monitor.joint_names) if strict else None
        if why:
            raise StreamError(f"{where}{why}")
        res = monitor.push(frame)
        out.write(json.dumps(_clean(res.as_dict())) + "\n")
        if res.event is not None:
            out.write(json.dumps(_clean(res.event.as_dict())) + "\n")
        out.flush()
        n += 1
    return n
