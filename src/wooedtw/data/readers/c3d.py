"""C3D files in: the format of optical motion capture (read with the `c3d` package).

A C3D file holds 3-D points at one rate (marker positions and, from a processed capture,
model outputs such as Plug-in Gait's ``LHipAngles``) and analog channels at another
(force plates, EMG). `read_c3d` gives one file's points (missing samples NaN), which of
them are angles, and its analog channels; `read_c3d_folder` makes a data set of one
movement from a folder of them, as `wooedtw.data.readers.uiprmd.read_uiprmd` does from UI-PRMD's
text files: joints from the angle outputs (Euler angles in degrees, `euler` order; the
first joint relative to its first frame), optionally marker positions as vector channels,
and segments from a `SegmentSignal` on the markers or angles.

Mirroring: Plug-in Gait reports left and right angles with the same clinical signs
(flexion, adduction, internal rotation positive on both sides), so a pair's values carry
over (axis ``none``) and a midline output (pelvis, thorax, head) reflects in its lateral
axis y; z points up. Files whose angles are not Plug-in Gait's get theirs estimated from
the standing frames (`Dataset.mirror`).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import c3d
import numpy as np

from ...settings import Settings
from ..channels import Channel, lift, rotation_channels
from ..files import files_below
from ..info import movement_ranges
from ..mirroring import stated_reflection
from ..recording import Dataset
from ..rotations import euler_to_wxyz, fill_missing, relative_to_first
from ..segmenting import PhaseRule, SegmentSignal, checked_rule, segment_read
from ..takes import Take, take_id
from .base import DatasetSpec, Reader, ReadOptions, SourceFile, frame_rate_of, subject_of

#: Point groups of model outputs other than angles (C3D POINT parameters).
_OTHER_OUTPUTS = ("FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")
_UNITS_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}


@dataclass(frozen=True)
class C3DFile:
    """One C3D file's content.

    Attributes
    ----------
    path : Path
    labels : tuple of str
        Point labels, in file order.
    points : ndarray, shape (T, P, 3)
        Positions in mm (angles in degrees); NaN where the file marks a sample invalid.
    rate : float
        Frames per second of the points.
    angles : tuple of str
        The labels that are angles (``POINT:ANGLES``, or labels ending in ``Angles``).
    outputs : tuple of str
        Other model outputs (forces, moments, powers, scalars): neither angle nor marker.
    analog_labels : tuple of str
    analog : ndarray, shape (S, A)
        Analog samples (``analog_rate`` per second, a multiple of `rate`), scaled as the
        file says.
    analog_rate : float
    """

    path: Path
    labels: tuple[str, ...]
    points: np.ndarray
    rate: float
    angles: tuple[str, ...]
    outputs: tuple[str, ...]
    analog_labels: tuple[str, ...]
    analog: np.ndarray
    analog_rate: float

    @property
    def markers(self) -> tuple[str, ...]:
        """The labels that are marker positions."""
        return tuple(n for n in self.labels if n not in self.angles and n not in self.outputs)

    def table(self, names: Sequence[str]) -> np.ndarray:
        """Points (T, len(names), 3) of the named labels; ValueError naming a missing one."""
        missing = [n for n in names if n not in self.labels]
        if missing:
            more = " ..." if len(self.labels) > 12 else ""
            raise ValueError(f"{self.path}: no point {missing[0]!r} (has "
                             f"{', '.join(self.labels[:12])}{more})")
        return self.points[:, [self.labels.index(n) for n in names]]


def _param_strings(reader, group: str, name: str) -> tuple[str, ...]:
    g = reader.get(group)
    p = g.get(name) if g is not None else None
    if p is None:
        return ()
    try:
        values = tuple(s.strip() for s in np.asarray(p.string_array).ravel())
        return values or (p.string_value.strip(),)  # a single string has no dimensions
    except Exception:  # noqa: BLE001  (a parameter of another type: not labels)
        return ()


def read_c3d(path: str | Path, units: str = "mm") -> C3DFile:
    """Read one C3D file; ValueError naming the file for anything it cannot read. `units`
    is the points' length unit where the file has no POINT:UNITS."""
    path = Path(path)
    try:
        with open(path, "rb") as fh, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the package warns of odd but readable headers
            reader = c3d.Reader(fh)
            labels = tuple(s.strip() for s in reader.point_labels)
            units = (_param_strings(reader, "POINT", "UNITS") or (units,))[0].lower()
            frames, analog = [], []
            for _, points, samples in reader.read_frames():
                xyz = np.array(points[:, :3], dtype=np.float64)
                xyz[points[:, 3] < 0] = np.nan  # a negative residual: not measured
                frames.append(xyz)
                analog.append(np.asarray(samples, dtype=np.float64).T)
            angle_labels = _param_strings(reader, "POINT", "ANGLES")
            others = sum((_param_strings(reader, "POINT", g) for g in _OTHER_OUTPUTS), ())
            analog_labels = tuple(s.strip() for s in reader.analog_labels) \
                if reader.analog_used else ()
            rate, analog_rate = float(reader.point_rate), float(reader.analog_rate or 0.0)
            declared = int(reader.frame_count)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except Exception as exc:  # noqa: BLE001  (a corrupt file: the package's parser raises
        # anything from struct.error and IndexError to AssertionError on a bad header)
        raise ValueError(f"{path}: not a readable C3D file ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:100]})") from None
    if not frames:
        raise ValueError(f"{path}: no frames")
    if len(frames) != declared:  # the package only warns of a file cut short
        raise ValueError(f"{path}: {len(frames)} frames read, its header says {declared} "
                         "(the file is cut short or damaged)")
    size = path.stat().st_size
    if size % 512:  # a C3D file is whole 512-byte blocks: the last one's end is lost
        raise ValueError(f"{path}: {size} bytes, not whole 512-byte blocks (the file is cut "
                         "short or damaged)")
    if not (np.isfinite(rate) and 0 < rate <= 100_000):
        raise ValueError(f"{path}: point rate {rate} is not a frame rate (0-100000 Hz)")
    if units not in _UNITS_MM:
        raise ValueError(f"{path}: POINT:UNITS {units!r} is not one of mm, cm, m, in")
    points = np.stack(frames)
    angles = tuple(n for n in labels if n in angle_labels) or tuple(
        n for n in labels if n.endswith("Angles"))
    outputs = tuple(n for n in labels if n in others and n not in angles)
    markers = [k for k, n in enumerate(labels) if n not in angles and n not in outputs]
    points[:, markers] *= _UNITS_MM[units]
    width = len(analog_labels)
    samples = np.concatenate(analog) if width and analog else np.zeros((0, width))
    return C3DFile(path, labels, points, rate, angles, outputs, analog_labels,
                   samples[:, :width], analog_rate)


def _subject(path: Path, folder: Path, pattern: str) -> str:
    rel = path.relative_to(folder)
    if len(rel.parts) > 1:  # folder/subject/trial.c3d
        return rel.parts[0]
    m = re.search(pattern, path.stem)
    return m.group(1) if m and m.groups() else (m.group(0) if m else path.stem)


def read_c3d_folder(folder: str | Path, action: str, segment_names: Sequence[str],
                    signal: SegmentSignal, *, joints: Sequence[str] = (),
                    vectors: Sequence[str] = (), origin: Sequence[str] = (),
                    vector_scale: float = 1000.0, euler: str = "YXZ", max_gap: int = 30,
                    phase_rule: PhaseRule | None = None, min_share: float = 1.0,
                    subject_pattern: str = r"^([^_\-\s]+)",
                    progress: Callable[[int, int], None] | None = None,
                    report: Callable[[str], None] | None = None) -> Dataset:
    """A data set of one movement from the C3D files below `folder` (one repetition each).

    Parameters
    ----------
    folder : path
        ``*.c3d`` files, directly or one folder per subject.
    action, segment_names
        The movement's name and its five segment names (the phase rule labels five).
    signal : SegmentSignal
        What gives the segments: markers, a marker distance, or an angle output (its
        component by position, Y, X, Z standing for the first, second, third value).
    joints : sequence of str
        Angle outputs to align on (default: every one the first file has).
    vectors, origin : sequence of str
        Markers to align on as vector channels (`wooedtw.data.channels`), each relative to
        the mean of the `origin` markers in the same frame (so a person may stand anywhere),
        with scale `vector_scale` mm; what a file without angle outputs aligns on.
    euler : str
        Rotation order of the angle outputs (scipy notation; Plug-in Gait: YXZ).
    subject_pattern : str
        Regular expression whose first group in a file's stem is its subject (files
        directly in `folder`).

    Raises
    ------
    ValueError
        One line naming the file and the problem, or the action when too many recordings
        cannot be segmented (`min_share`).
    """
    folder = Path(folder)
    files = files_below(folder, ".c3d")
    rule = checked_rule(phase_rule, signal, segment_names)
    sides = [signal, signal.mirrored()] if signal.side == "either" else [signal]
    read, names, rate, plugin_gait = [], None, None, False
    for count, path in enumerate(files, start=1):
        f = read_c3d(path)
        if names is None:
            names = tuple(joints) or f.angles
            if not names and not vectors:
                raise ValueError(f"{path}: no angle outputs (POINT:ANGLES or labels ending "
                                 f"in 'Angles'); name markers to align on with vectors")
            rate = f.rate
            plugin_gait = bool(names) and all(n.endswith("Angles") for n in names)
        if f.rate != rate:
            raise ValueError(f"{path}: {f.rate:g} frames per second, {files[0].name} has "
                             f"{rate:g}")
        signal.check_names(f.markers, f.angles)
        parts, held_parts = [], []
        if names:
            ang = f.table(names)
            q = euler_to_wxyz(np.nan_to_num(ang), euler)
            q[~np.isfinite(ang).all(axis=2)] = np.nan
            q, held = fill_missing(q, max_gap)
            q[:, 0] = relative_to_first(q[:, 0])
            parts.append(q)
            held_parts.append(held)
        if vectors:
            base = f.table(origin).mean(axis=1, keepdims=True) if origin else 0.0
            rel = f.table(vectors) - base
            gone = ~np.isfinite(rel).all(axis=2)
            v = lift(np.nan_to_num(rel), vector_scale)
            v[gone] = np.nan
            v, held = fill_missing(v, max_gap)
            parts.append(v)
            held_parts.append(held)
        q, held = np.concatenate(parts, axis=1), np.concatenate(held_parts, axis=1)
        angle_table = f.table(f.angles) if f.angles else np.zeros((len(q), 0, 3))
        values = [s.extract(angle_table, f.table(f.markers), f.angles, f.markers)
                  for s in sides]
        rid = path.relative_to(folder).with_suffix("").as_posix().replace("/", "_")
        read.append((rid, _subject(path, folder, subject_pattern), path, path, q, values,
                     held, None))
        if progress is not None:
            progress(count, len(files))
    recs, excluded, direction = segment_read(read, signal, sides, rate, rule, min_share,
                                             action, report)
    channels = ()
    if vectors:
        channels = rotation_channels(names) + tuple(
            Channel(m, "vector", vector_scale, "mm") for m in vectors)
    joint_names = tuple(names) + tuple(vectors)
    label = f"{signal.describe()}{' or its mirror' if len(sides) == 2 else ''}, {direction}s"
    return Dataset(action, joint_names, tuple(segment_names), tuple(recs), signal=label,
                   excluded=excluded, channels=channels,
                   reflection=stated_reflection("plug-in-gait", joint_names)
                   if plugin_gait and not vectors else None)


def what_moves(folder: str | Path, progress: Callable[[int, int], None] | None = None):
    """`wooedtw.data.info.movement_ranges` of the C3D files below `folder`: markers (mm)
    and angle outputs (degrees, components in file order)."""
    files = files_below(folder, ".c3d")

    def tables(path):
        f = read_c3d(path)
        out = {"marker": (f.table(f.markers), f.markers, "xyz", "mm")}
        if f.angles:
            out["angle"] = (f.table(f.angles), f.angles, "123", "deg")
        return out

    return movement_ranges(files, tables, progress)


@dataclass(frozen=True)
class C3DOptions(Settings):
    """The C3D reader's own options (a source's ``options``; `read_c3d_folder` says what
    each does).

    Attributes
    ----------
    vectors : tuple of str
        Markers to align on as vector channels, relative to the mean of `origin`.
    origin : tuple of str
        Markers whose mean each of `vectors` is taken from.
    vector_scale : float
        Scale of those vector channels, mm.
    euler : str
        Rotation order of the angle outputs (Plug-in Gait: YXZ).
    """

    section = "options"
    vectors: tuple[str, ...] = ()
    origin: tuple[str, ...] = ()
    vector_scale: float = 1000.0
    euler: str = "YXZ"

    def check(self) -> None:
        if not 0 < self.vector_scale <= 1e6:
            raise ValueError(f"vector_scale: must be in (0, 1e6] mm, got {self.vector_scale}")
        if len(self.euler) != 3 or set(self.euler.upper()) - set("XYZ"):
            raise ValueError(f"euler: three of X, Y, Z (e.g. YXZ), got {self.euler!r}")


class C3DReader(Reader):
    """C3D: each file a take (its angle outputs as rotations, markers as vectors)."""

    name = "c3d"
    summary = "C3D files of optical motion capture (markers, angle outputs), read with c3d"
    suffixes = (".c3d",)
    unread = ()
    options = C3DOptions

    selects_joints = True

    def take(self, f: SourceFile, opts: ReadOptions, own=None) -> Take:
        own = own or C3DOptions()
        c = read_c3d(f.path, opts.units or "mm")
        names = tuple(opts.joints) or c.angles
        if not names and not own.vectors:
            raise ValueError(f"{f.path}: no angle outputs (POINT:ANGLES or labels ending in "
                             "'Angles'); name markers to align on with the option vectors")
        parts = []
        if names:
            ang = c.table(names)
            q = euler_to_wxyz(np.nan_to_num(ang), own.euler)
            q[~np.isfinite(ang).all(axis=2)] = np.nan
            parts.append(q)
        channels = ()
        if own.vectors:
            base = c.table(own.origin).mean(axis=1, keepdims=True) if own.origin else 0.0
            rel = c.table(own.vectors) - base
            v = lift(np.nan_to_num(rel), own.vector_scale)
            v[~np.isfinite(rel).all(axis=2)] = np.nan
            parts.append(v)
            channels = rotation_channels(names) + tuple(
                Channel(m, "vector", own.vector_scale, "mm") for m in own.vectors)
        q, _ = fill_missing(np.concatenate(parts, axis=1), opts.max_gap)
        joint_names = tuple(names) + tuple(own.vectors)
        plugin_gait = bool(names) and all(n.endswith("Angles") for n in names)
        subject = subject_of(f, opts)
        return Take(take_id(subject, f.relative), subject, q,
                    frame_rate_of(f, opts, c.rate), joint_names, channels, str(f.path),
                    stated_reflection("plug-in-gait", joint_names)
                    if plugin_gait and not own.vectors else None, True,
                    c.table(c.markers), c.markers,
                    c.table(c.angles) if c.angles else None, c.angles, "123")

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress=None, report=None) -> Dataset:
        opts, own = opts or ReadOptions(), own or C3DOptions()
        return read_c3d_folder(source, spec.action, spec.segment_names, spec.signal,
                               joints=opts.joints, vectors=own.vectors, origin=own.origin,
                               vector_scale=own.vector_scale, euler=own.euler,
                               max_gap=opts.max_gap, phase_rule=spec.phase_rule,
                               min_share=spec.min_share,
                               subject_pattern=opts.subject_pattern, progress=progress,
                               report=report)
