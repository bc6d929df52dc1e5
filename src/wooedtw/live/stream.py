"""`wooedtw monitor`: frames in (a file or standard input), one JSON line per frame and
per event out, flushed as it goes, so it can sit in a pipe behind any capture software.

Input: one frame per line, K x 4 quaternion components (w, x, y, z per joint, joints in
the templates file's order), as comma-separated numbers or as a JSON line (a flat list, a
list of K lists of 4, or an object with key "frame" holding either). Blank lines and lines
starting with '#' are skipped. A joint given as NaN or a zero-length quaternion (occlusion,
a lost marker) is held at its last good value and named in the frame's line
(`missing_joints`); a line without any usable joint, or with the wrong number of values,
is a missing frame. With `strict`, any of these stops the run with the line number.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np


class StreamError(ValueError):
    """A bad input line under --strict (the CLI exits with code 2)."""


def parse_frame(line: str, n_joints: int, lineno: int) -> np.ndarray:
    """One input line as a (K, 4) frame; ValueError says what is wrong with it."""
    text = line.strip()
    if text.startswith(("[", "{")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"line {lineno}: not valid JSON ({exc.msg})") from None
        if isinstance(doc, dict):
            doc = doc.get("frame")
        try:
            values = np.asarray(doc, dtype=np.float64).ravel()
        except (TypeError, ValueError):
            raise ValueError(f"line {lineno}: the frame is not a list of numbers") from None
    else:
        try:
            values = np.array([float(x) for x in text.split(",")])
        except ValueError:
            raise ValueError(f"line {lineno}: not comma-separated numbers") from None
    if values.size != 4 * n_joints:
        raise ValueError(f"line {lineno}: {values.size} values, expected {4 * n_joints} "
                         f"({n_joints} joints x 4)")
    return values.reshape(n_joints, 4)


def _clean(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def run_stream(monitor, lines, out=None, strict: bool = False) -> int:
    """Feed input lines through `monitor`, writing JSON lines to `out`; returns the
    number of frames read."""
    out = out or sys.stdout
    n = 0
    for lineno, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            frame = parse_frame(line, monitor.n_joints, lineno)
        except ValueError as exc:
            if strict:
                raise StreamError(str(exc)) from None
            res = monitor.push(np.full((monitor.n_joints, 4), np.nan))
            d = res.as_dict()
            d["error"] = str(exc)
            out.write(json.dumps(d) + "\n")
            out.flush()
            n += 1
            continue
        if strict and not np.isfinite(frame).all():
            raise StreamError(f"line {lineno}: NaN or infinite value")
        res = monitor.push(frame)
        out.write(json.dumps(_clean(res.as_dict())) + "\n")
        if res.event is not None:
            out.write(json.dumps(_clean(res.event.as_dict())) + "\n")
        out.flush()
        n += 1
    return n
