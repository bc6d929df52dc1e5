"""Camera pose landmarks in: what a pose estimator (MediaPipe Pose: 33 landmarks per frame)
writes, as arrays, tables or JSON lines, one take per video (`wooedtw.data.landmarks` makes
the channels).

Files (each one video unless said):

- ``.npy``: an array (frames, 33, 3) or (frames, 33, 4), landmarks in MediaPipe's order, x, y,
  z and optionally visibility; a frame of NaN or of zeros has nobody in view.
- ``.npz`` (or ``.npz.xz``): key ``landmarks`` as above, optionally ``detected`` (frames,) of
  booleans; with ``offsets`` (videos + 1,) and ``videos`` (names) too, many videos in one
  file (video i is rows ``offsets[i]:offsets[i + 1]``: the RepCount pose package), one take
  each, named by its video.
- ``.csv``: a row per frame, columns ``<landmark>_x``, ``<landmark>_y``, ``<landmark>_z`` and
  optionally ``<landmark>_visibility`` by MediaPipe name (``left_wrist_x``), and optionally
  ``time`` (seconds, which gives the frame rate); empty cells are missing.
- ``.jsonl`` / ``.ndjson``: a line per frame: a list of 33 ``[x, y, z]`` or ``[x, y, z,
  visibility]``, or an object with ``"landmarks"`` holding that list or a mapping of names to
  points, optionally ``"time"``; ``null``, ``[]`` or ``{"landmarks": null}`` when nobody is in
  view (what an app writes per camera frame, and what ``wooedtw monitor`` reads).

Files carry no frame rate unless they have times: give it (``--frame-rate``). Times are
seconds: steps that make fewer than 1 or more than 1000 frames per second (milliseconds
taken for seconds) are refused.

Refused, in one line naming the file (and the frame or line): values that are not real
numbers (complex, text), an infinite value, a visibility outside [0, 1] (MediaPipe's is a
probability), a CSV without the columns of a landmark kept, a column twice, and a
recording in which nobody is in view in any frame (every frame NaN, zeros or below
``min_visibility``).
"""

from __future__ import annotations

import csv
import io
import json
import lzma
import re
import tokenize
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd

from ..landmarks import MEDIAPIPE, LandmarkOptions, normalised, normalised_channel_values
from ..takes import Take, take_id
from .base import Reader, ReadOptions, SourceFile, frame_rate_of, subject_of

#: what numpy raises on a damaged .npy or .npz (its header is Python literal syntax)
_NPY_ERRORS = (OSError, ValueError, EOFError, SyntaxError, tokenize.TokenError, MemoryError,
               OverflowError, zipfile.BadZipFile, lzma.LZMAError)
_COLUMN = re.compile(r"^(?P<name>[a-z_]+)_(?P<axis>x|y|z|visibility)$")
#: no landmark coordinate of an image is beyond this (they come in image widths)
MAX_VALUE = 1e6
#: the frame rates a camera's times can give (fewer: times in milliseconds, not seconds)
RATES = (1.0, 1000.0)


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def _checked_points(path, p: np.ndarray, where: str = "") -> np.ndarray:
    p = np.asarray(p)
    if np.iscomplexobj(p):
        raise ValueError(f"{path}: {where}landmarks are complex numbers, not real ones")
    if p.dtype == object or not np.issubdtype(p.dtype, np.number):
        raise ValueError(f"{path}: {where}landmarks are not numbers")
    p = p.astype(np.float64)
    if p.ndim != 3 or p.shape[1] != len(MEDIAPIPE) or p.shape[2] not in (3, 4):
        raise ValueError(f"{path}: {where}landmarks have shape {p.shape}, expected (frames, "
                         f"{len(MEDIAPIPE)}, 3 or 4) in MediaPipe's order")
    if p.shape[0] < 2:
        raise ValueError(f"{path}: {where}fewer than two frames")
    if np.isinf(p).any() or (np.abs(p[np.isfinite(p)]) > MAX_VALUE).any():
        raise ValueError(f"{path}: {where}a landmark value is infinite or beyond {MAX_VALUE:g}")
    if p.shape[2] == 4:
        v = p[..., 3]
        with np.errstate(invalid="ignore"):
            odd = np.argwhere(np.isfinite(v) & ((v < 0) | (v > 1)))
        if len(odd):
            t, k = odd[0]
            raise ValueError(f"{path}: {where}frame {t}: {MEDIAPIPE[k]} has visibility "
                             f"{v[t, k]:g}, expected 0 to 1 (MediaPipe's)")
    return p


def _checked_times(path, times: np.ndarray, what: str) -> np.ndarray:
    """Times in seconds from 0; ValueError naming the file where they do not increase or
    give no frame rate a camera has (`RATES`)."""
    if not (np.isfinite(times).all() and (np.diff(times) > 0).all()):
        raise ValueError(f"{path}: 'time' must be numbers increasing {what} by {what}")
    step = float(np.median(np.diff(times)))
    if not RATES[0] <= 1.0 / step <= RATES[1]:
        raise ValueError(f"{path}: 'time' steps by {step:g} per frame, {1.0 / step:.3g} frames "
                         f"per second: 'time' is in seconds (milliseconds: divide by 1000), "
                         f"a camera's {RATES[0]:g} to {RATES[1]:g} frames per second")
    return times - times[0]


def _bytes(path: Path) -> bytes:
    """A file's bytes, read once (a FIFO can be read only once)."""
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, expected a landmarks file") from None


def _npz(path: Path):
    try:
        if path.name.lower().endswith(".xz"):
            with lzma.open(path) as fh:
                data = io.BytesIO(fh.read())
        else:  # numpy seeks: a FIFO's bytes are read first
            data = path if path.is_file() else io.BytesIO(_bytes(path))
        return np.load(data, allow_pickle=False)
    except _NPY_ERRORS as exc:
        raise ValueError(f"{path}: not a readable .npz ({_first_line(exc)})") from None


def read_arrays(path) -> list[tuple[str, np.ndarray, None]]:
    """The videos of a ``.npy`` or ``.npz(.xz)`` file: (name, landmarks (T, 33, 3|4) with NaN
    where nobody is in view, times None); name "" for a file of one video."""
    path = Path(path)
    if path.name.lower().endswith(".npy"):
        try:  # numpy seeks: a FIFO's bytes are read first
            data = path if path.is_file() else io.BytesIO(_bytes(path))
            return [("", _checked_points(path, np.load(data, allow_pickle=False)), None)]
        except _NPY_ERRORS as exc:
            if str(exc).startswith(str(path)):
                raise
            raise ValueError(f"{path}: not a readable .npy ({_first_line(exc)})") \
                from None
    z = _npz(path)
    with z:
        if "landmarks" not in z.files:
            raise ValueError(f"{path}: no 'landmarks' array (it has {', '.join(z.files)})")
        try:
            lm = z["landmarks"]
            detected = z["detected"] if "detected" in z.files else None
            offsets = z["offsets"] if "offsets" in z.files else None
            videos = z["videos"] if "videos" in z.files else None
        except _NPY_ERRORS as exc:
            raise ValueError(f"{path}: an array is unreadable "
                             f"({_first_line(exc)})") from None
    lm = np.asarray(lm, dtype=np.float64) if np.issubdtype(np.asarray(lm).dtype, np.number) \
        else np.asarray(lm)
    if detected is not None:
        detected = np.asarray(detected)
        if detected.shape != (len(lm),) or detected.dtype != bool:
            raise ValueError(f"{path}: 'detected' must be {len(lm)} booleans, got "
                             f"{detected.dtype} {detected.shape}")
        lm = np.array(lm, dtype=np.float64)
        lm[~detected] = np.nan
    if offsets is None:
        return [("", _checked_points(path, lm), None)]
    offsets = np.asarray(offsets)
    if videos is None:
        raise ValueError(f"{path}: 'offsets' without 'videos' (the videos' names)")
    names = [str(v) for v in np.asarray(videos).ravel()]
    if (offsets.ndim != 1 or not np.issubdtype(offsets.dtype, np.integer)
            or len(offsets) != len(names) + 1 or offsets[0] != 0
            or offsets[-1] != len(lm) or (np.diff(offsets) < 0).any()):
        raise ValueError(f"{path}: 'offsets' must be {len(names) + 1} increasing whole "
                         f"numbers from 0 to {len(lm)}")
    if len(set(names)) != len(names):
        raise ValueError(f"{path}: a video name is given twice in 'videos'")
    return [(n, _checked_points(path, lm[a:b], f"video {n}: "), None)
            for n, a, b in zip(names, offsets[:-1], offsets[1:], strict=True)]


def read_landmark_table(path, needed=()) -> tuple[np.ndarray, np.ndarray | None]:
    """A ``.csv`` of landmarks (see the module docstring): (T, 33, 4) with visibility 1
    where the table has none, NaN where a value is missing, and the times or None;
    `needed` landmarks (the ones kept) must have their columns."""
    path = Path(path)
    data = _bytes(path)
    try:
        t = pd.read_csv(io.BytesIO(data))
        head = next(csv.reader(io.StringIO(data.split(b"\n", 1)[0].decode("utf-8-sig"))),
                    [])
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError,
            OSError) as exc:
        raise ValueError(f"{path}: not a table ({_first_line(exc)})") from None
    head = [c.strip() for c in head]
    twice = next((c for c in head if head.count(c) > 1), None)
    if twice is not None:  # (pandas would call the second one 'nose_x.1')
        raise ValueError(f"{path}: column {twice!r} twice")
    cols: dict[str, dict[str, str]] = {}
    for c in t.columns:
        m = _COLUMN.match(str(c).strip())
        if m and m["name"] in MEDIAPIPE:
            cols.setdefault(m["name"], {})[m["axis"]] = c
        elif str(c).strip() not in ("time", "frame"):
            raise ValueError(f"{path}: column {c!r} is neither time, frame nor "
                             "<landmark>_<x|y|z|visibility> of a MediaPipe landmark")
    if not cols:
        raise ValueError(f"{path}: no landmark columns (<landmark>_x, e.g. left_wrist_x)")
    for name, axes in cols.items():
        absent = [a for a in "xyz" if a not in axes]
        if absent:
            raise ValueError(f"{path}: landmark {name} has no column {name}_{absent[0]}")
    lost = [n for n in needed if n not in cols]
    if lost:
        raise ValueError(f"{path}: no columns of the kept landmark {lost[0]} ({lost[0]}_x, "
                         f"{lost[0]}_y, ...; keep: {', '.join(needed)})")
    if len(t) < 2:
        raise ValueError(f"{path}: fewer than two frames")
    try:
        values = t[[c for a in cols.values() for c in a.values()]].apply(
            pd.to_numeric, errors="raise")
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{path}: a value is not a number ({exc})") from None
    p = np.full((len(t), len(MEDIAPIPE), 4), np.nan)
    p[..., 3] = 1.0
    for name, axes in cols.items():
        k = MEDIAPIPE.index(name)
        for i, a in enumerate(("x", "y", "z", "visibility")):
            if a in axes:
                p[:, k, i] = values[axes[a]].to_numpy(dtype=np.float64)
    _checked_points(path, p)
    times = None
    if "time" in t.columns:
        times = _checked_times(path, pd.to_numeric(t["time"], errors="coerce").to_numpy(
            dtype=np.float64), "row")
    return p, times


def landmark_line(doc, where: str) -> np.ndarray | None:
    """One frame of a JSON line (already parsed, see the module docstring) as (33, 4)
    landmarks with visibility (1 where not given), or None where nobody is in view;
    ValueError naming `where` otherwise."""
    if isinstance(doc, dict):
        if "landmarks" not in doc:
            raise ValueError(f"{where}: an object without 'landmarks'")
        doc = doc["landmarks"]
    if doc is None or doc == []:
        return None
    out = np.full((len(MEDIAPIPE), 4), np.nan)
    out[:, 3] = 1.0
    if isinstance(doc, dict):
        unknown = [k for k in doc if k not in MEDIAPIPE]
        if unknown:
            raise ValueError(f"{where}: {str(unknown[0])[:30]!r} is no MediaPipe landmark")
        items = [(MEDIAPIPE.index(k), v) for k, v in doc.items()]
    elif isinstance(doc, list):
        if len(doc) != len(MEDIAPIPE):
            raise ValueError(f"{where}: {len(doc)} landmarks, expected {len(MEDIAPIPE)} "
                             "(MediaPipe's order) or an object of names")
        items = list(enumerate(doc))
    else:
        raise ValueError(f"{where}: landmarks must be a list of [x, y, z] or an object")
    for k, v in items:
        if v is None:
            continue
        if (not isinstance(v, list) or len(v) not in (3, 4)
                or not all(isinstance(x, int | float) and not isinstance(x, bool)
                           or x is None for x in v)):
            raise ValueError(f"{where}: landmark {MEDIAPIPE[k]} is not [x, y, z] or "
                             "[x, y, z, visibility] of numbers")
        try:
            vals = np.array([np.nan if x is None else float(x) for x in v])
        except OverflowError:  # a JSON integer of 400 digits
            raise ValueError(f"{where}: landmark {MEDIAPIPE[k]} holds a number too large "
                             "for a float") from None
        if np.isinf(vals).any() or (np.abs(vals[np.isfinite(vals)]) > MAX_VALUE).any():
            raise ValueError(f"{where}: landmark {MEDIAPIPE[k]} holds a value that is "
                             f"infinite or beyond {MAX_VALUE:g}")
        if len(vals) == 4 and np.isfinite(vals[3]) and not 0 <= vals[3] <= 1:
            raise ValueError(f"{where}: landmark {MEDIAPIPE[k]} has visibility "
                             f"{vals[3]:g}, expected 0 to 1 (MediaPipe's)")
        out[k, :len(vals)] = vals
    return out


def read_landmark_lines(path) -> tuple[np.ndarray, np.ndarray | None]:
    """A ``.jsonl`` of landmark lines: (T, 33, 4) (NaN where nobody is in view) and the
    times or None."""
    path = Path(path)
    try:
        text = _bytes(path).decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start + 1})") from None
    frames, times = [], []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        where = f"{path}: line {lineno}"
        try:
            doc = json.loads(line)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise ValueError(f"{where}: not valid JSON ({getattr(exc, 'msg', 'too deep')})") \
                from None
        p = landmark_line(doc, where)
        frames.append(np.full((len(MEDIAPIPE), 4), np.nan) if p is None else p)
        t = doc.get("time") if isinstance(doc, dict) else None
        if t is not None and (isinstance(t, bool) or not isinstance(t, int | float)):
            raise ValueError(f"{where}: time {str(t)[:20]!r} is not a number")
        if t is not None and abs(t) > 1e7:
            raise ValueError(f"{where}: time {str(t)[:20]} is beyond 1e7 s")
        times.append(t)
    if len(frames) < 2:
        raise ValueError(f"{path}: fewer than two frames")
    stamps = None
    if all(t is not None for t in times):
        stamps = _checked_times(path, np.array(times, dtype=np.float64), "line")
    elif any(t is not None for t in times):
        raise ValueError(f"{path}: 'time' on some lines only")
    return np.stack(frames), stamps


def _needed(own: LandmarkOptions) -> tuple[str, ...]:
    """The landmarks the channels are made from."""
    if own.representation == "positions":
        return own.kept()
    return tuple(n for n in own.kept() if any(n in b for b in own.bones()))


def _rate_of(times: np.ndarray | None) -> float | None:
    if times is None or len(times) < 2:
        return None
    return float(1.0 / np.median(np.diff(times)))


class LandmarksReader(Reader):
    """Camera pose landmarks: each video one take."""

    name = "landmarks"
    summary = ("camera pose landmarks (MediaPipe's 33): .npy, .npz(.xz), .csv of "
               "<landmark>_x/_y/_z columns, .jsonl of a frame per line")
    suffixes = (".npy", ".npz", ".npz.xz", ".csv", ".jsonl", ".ndjson")
    options = LandmarkOptions

    def videos(self, f: SourceFile, own: LandmarkOptions | None = None
               ) -> list[tuple[str, np.ndarray, np.ndarray | None]]:
        name = f.path.name.lower()
        if name.endswith((".npy", ".npz", ".npz.xz")):
            if not f.path.exists():
                raise ValueError(f"{f.path}: missing")
            return read_arrays(f.path)
        if name.endswith(".csv"):
            return [("", *read_landmark_table(f.path, _needed(own or LandmarkOptions())))]
        return [("", *read_landmark_lines(f.path))]

    def file_takes(self, f: SourceFile, opts: ReadOptions, own=None) -> list[Take]:
        own = own or LandmarkOptions()
        out = []
        videos = self.videos(f, own)
        for video, points, times in videos:
            rel = f"{Path(f.relative).parent / Path(video).stem}" if video else f.relative
            rel = rel.removeprefix("./")
            subject = subject_of(SourceFile(f.path, rel, f.subject, f.frame_rate), opts)
            # one video of an archive may have nobody in view (its count is then 0); a
            # recording of its own, or an archive of nothing else, says nothing
            out.append(self._take(f, rel, subject, points, times, opts, own, video,
                                  refuse_empty=len(videos) == 1))
        if len(out) > 1 and not any(np.isfinite(t.frames).any() for t in out):
            raise ValueError(f"{f.path}: nobody in view in any frame of its {len(out)} "
                             f"videos")
        return out

    def take(self, f: SourceFile, opts: ReadOptions, own=None) -> Take:
        return self.file_takes(f, opts, own)[0]

    def _take(self, f, rel, subject, points, times, opts, own, video,
              refuse_empty: bool = True) -> Take:
        where = f"{f.path}" + (f" video {video}" if video else "")
        rate = frame_rate_of(f, opts, _rate_of(times))
        channels = own.channels()
        xyz = normalised(points, own.min_visibility)
        frames = normalised_channel_values(xyz, channels)
        if refuse_empty and not np.isfinite(frames).any():
            raise ValueError(f"{where}: nobody in view in any of its {len(frames)} frames "
                             "(each frame NaN, zeros, or its kept landmarks' visibility under "
                             f"min_visibility {own.min_visibility:g})")
        return Take(take_id(subject, rel), subject, frames, rate,
                    tuple(c.name for c in channels), channels, where, None, False,
                    raw={"landmark": (xyz, MEDIAPIPE, "frame")}, times=times)
