"""BVH in: a folder of takes, each with a segment sidecar, or whole takes (`read_take`).

The `bvh` package parses the hierarchy and motion; each joint's rotation channels are
applied in the order the file lists them, as intrinsic rotations (the BVH convention).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ...settings import Settings
from ..recording import Dataset, Recording, segments_from_starts
from ..rotations import euler_to_wxyz, relative_to_first, without_heading
from ..takes import Take, take_id
from .base import DatasetSpec, Reader, ReadOptions, SourceFile, frame_rate_of, subject_of


def read_bvh(path: str | Path, joint_map: dict[str, str] | None = None,
             joints: Sequence[str] | None = None, root: str = "first"
             ) -> tuple[np.ndarray, float, tuple[str, ...]]:
    """Local joint rotations of a BVH file as quaternions.

    Returns ``(rotations (T, K, 4), frame_rate, joint_names)``. Each joint's rotation
    channels are applied in the order the file lists them, as intrinsic rotations (the BVH
    convention); the root is expressed relative to its first frame (`root` 'first'), with
    its turn about the vertical y taken out ('free', for whole takes) or as the file has it
    ('room'). `joint_map` renames the file's joints to the motor action's skeleton;
    `joints` selects and orders them (by their new names).
    """
    from bvh import Bvh

    path = Path(path)
    try:
        text = path.read_text()
        doc = Bvh(text)
        names = doc.get_joints_names()
        n = doc.nframes
        frame_time = doc.frame_time
        channels = {j: doc.joint_channels(j) for j in names}
        starts = {j: doc.get_joint_channels_index(j) for j in names}
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not text (byte {exc.start})") from None
    except Exception as exc:  # noqa: BLE001  (the bvh package's parser raises anything
        # from StopIteration on an empty file to IndexError on a cut hierarchy)
        raise ValueError(f"{path}: not a readable BVH file ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:80]})") from None
    if n == 0 or not (np.isfinite(frame_time) and 1e-6 <= frame_time <= 10):
        raise ValueError(f"{path}: no frames or no frame time (Frame Time: {frame_time})")
    motion = _motion(path, text, doc, n, sum(len(c) for c in channels.values()))
    mapping = joint_map or {}
    new_names = [mapping.get(nm, nm) for nm in names]
    order = list(range(len(names))) if joints is None else []
    if joints is not None:
        for j in joints:
            if j not in new_names:
                raise ValueError(f"{path}: no joint {j!r} (joints: {new_names})")
            order.append(new_names.index(j))
    out = np.empty((n, len(order), 4))
    for k, idx in enumerate(order):
        name = names[idx]
        chans = channels[name]
        rot = [c for c in chans if c.lower().endswith("rotation")]
        if len(rot) != 3:
            raise ValueError(f"{path}: joint {name!r} has rotation channels {rot}, need 3")
        seq = "".join(c[0].upper() for c in rot)
        if sorted(seq) != ["X", "Y", "Z"]:
            raise ValueError(f"{path}: joint {name!r} has rotation channels {rot}, need "
                             "Xrotation, Yrotation and Zrotation")
        cols = [starts[name] + chans.index(c) for c in rot]
        out[:, k] = euler_to_wxyz(motion[:, cols], seq)
    at = order.index(0) if 0 in order else None
    if at is not None and root != "room":
        out[:, at] = (relative_to_first(out[:, at]) if root == "first"
                      else without_heading(out[:, at], "y"))
    return out, 1.0 / frame_time, tuple(new_names[i] for i in order)


def _motion(path: Path, text: str, doc, declared: int, width: int) -> np.ndarray:
    """The MOTION block's values (frames, channels), checked against the file: as many
    frames as `Frames:` says, `width` numbers on each (the joints' channels); ValueError
    naming the file, the line and what is wrong."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.strip().lower().startswith(
        "frame time")), None)
    rows = [(i + 1, line.split()) for i, line in enumerate(lines[start + 1:], start=start + 1)
            if line.strip()] if start is not None else []
    if len(rows) != declared:
        raise ValueError(f"{path}: {len(rows)} frames of motion, its header says Frames: "
                         f"{declared} (the file is cut short, or holds more)")
    out = np.empty((declared, width))
    for k, (no, parts) in enumerate(rows):
        if len(parts) != width:
            raise ValueError(f"{path}: line {no}: {len(parts)} values, its joints have "
                             f"{width} channels")
        try:
            out[k] = [float(v) for v in parts]
        except ValueError:
            bad = next(v for v in parts if not _is_number(v))
            raise ValueError(f"{path}: line {no}: {bad!r} is not a number") from None
    if not np.isfinite(out).all():
        k = int(np.flatnonzero(~np.isfinite(out).all(axis=1))[0])
        raise ValueError(f"{path}: line {rows[k][0]}: a value that is not finite")
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def read_segment_starts(path: str | Path, segment_names: Sequence[str], n_frames: int,
                        ) -> np.ndarray:
    """Per-frame segment indices from a sidecar CSV with columns ``segment,start`` (the
    first frame of each segment, in order)."""
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable CSV ({exc})") from None
    if list(table.columns) != ["segment", "start"]:
        raise ValueError(f"{path}: columns must be 'segment,start', got {list(table.columns)}")
    names = [str(s) for s in table["segment"]]
    if names != list(segment_names):
        raise ValueError(f"{path}: segments {names}, expected {list(segment_names)}")
    starts = pd.to_numeric(table["start"], errors="coerce")
    if starts.isna().any():
        raise ValueError(f"{path}: segment starts must be whole frame numbers")
    return segments_from_starts(starts.astype(int).tolist(), n_frames, str(path))


def read_bvh_folder(folder: str | Path, action: str, segment_names: Sequence[str],
                    joints: Sequence[str] | None = None,
                    joint_map: dict[str, str] | None = None,
                    subject_pattern: str = r"^(?P<subject>[^_]+)_") -> Dataset:
    """Every ``*.bvh`` in `folder` with its ``<name>.segments.csv`` sidecar."""
    folder = Path(folder)
    files = sorted(folder.glob("*.bvh"))
    if not files:
        raise ValueError(f"{folder}: no .bvh files")
    pattern = re.compile(subject_pattern)
    recs, names = [], None
    for path in files:
        q, rate, jn = read_bvh(path, joint_map, joints)
        if names is not None and jn != names:
            raise ValueError(f"{path}: joints {list(jn)} differ from earlier files")
        names = jn
        seg = read_segment_starts(path.with_suffix(".segments.csv"), segment_names, len(q))
        m = pattern.search(path.stem)
        if not m:
            raise ValueError(f"{path}: subject_pattern {subject_pattern!r} does not match")
        subject = m.group("subject") if "subject" in pattern.groupindex else m.group(1)
        recs.append(Recording(path.stem, q, seg, subject, rate, path.name))
    return Dataset(action, names, tuple(segment_names), tuple(recs))




@dataclass(frozen=True)
class BvhOptions(Settings):
    """The BVH reader's own options (a source's ``options``).

    Attributes
    ----------
    heading : {'free', 'room'}
        The root's rotation in a whole take: its turn about the vertical (y) taken out
        ('free'), or as the file has it ('room').
    """

    section = "options"
    heading: str = "free"

    def check(self) -> None:
        if self.heading not in ("free", "room"):
            raise ValueError(f"heading: free or room, got {self.heading!r}")


class BvhReader(Reader):
    """BVH: each file a take; as a data set, each file one repetition with a
    ``<name>.segments.csv`` sidecar."""

    name = "bvh"
    summary = "BVH motion files (a segment sidecar per file for one-repetition data sets)"
    suffixes = (".bvh",)
    options = BvhOptions

    selects_joints = True

    def take(self, f: SourceFile, opts: ReadOptions, own=None) -> Take:
        own = own or BvhOptions()
        q, rate, names = read_bvh(f.path, joints=opts.joints or None, root=own.heading)
        subject = subject_of(f, opts)
        return Take(take_id(subject, f.relative), subject, q, frame_rate_of(f, opts, rate),
                    names, (), str(f.path))

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress=None, report=None, joint_map=None) -> Dataset:
        opts = opts or ReadOptions()
        return read_bvh_folder(source, spec.action, spec.segment_names,
                               joints=opts.joints or None, joint_map=joint_map,
                               subject_pattern=opts.subject_pattern)
