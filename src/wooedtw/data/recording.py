"""Canonical recordings and data sets, and their on-disk format.

A **recording** is one repetition of a motor action: joint rotations as unit quaternions
(T, K, 4), a segment label per frame, subject, frame rate, joint names and provenance. A
**data set** is the recordings of one motor action sharing skeleton and segment vocabulary.

On disk (format version 1) a data set is a folder::

    dataset.json        {"format": "wooedtw-dataset", "version": 1, "action": ...,
                         "joint_names": [...], "segment_names": [...],
                         "segment_signal": "...", "excluded": [[recording, reason], ...]}
    manifest.csv        recording, subject, frames, frame_rate, source (one row each)
    recordings/<recording>.npz   rotations (T, K, 4) float64, segments (T,) int16,
                                 optional truth (T,), signal (T,) and signal_label,
                                 missing (T, K) bool
    (manifest.csv has a column ``correct`` (true / false) where the data say whether each
    repetition was done right, e.g. UI-PRMD's correct and incorrect executions)

Segments are stored as indices into ``segment_names``. Every file is written to a temporary
name and renamed into place, and a whole data set is written into a temporary folder that is
renamed at the end, so an interrupted run leaves no half-written data set behind.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from .channels import Channel
from .files import folder_in_place, read_json
from .mirroring import Reflection, estimate_reflection

FORMAT = "wooedtw-dataset"
VERSION = 1
MANIFEST_COLUMNS = ["recording", "subject", "frames", "frame_rate", "source"]


@dataclass(frozen=True)
class Recording:
    """One repetition of a motor action.

    Attributes
    ----------
    id : str
        Unique name within its data set (used as file name).
    rotations : ndarray, shape (T, K, 4)
        Unit quaternions (w, x, y, z); the root relative to its pose at the start of the
        action, every other joint relative to its parent.
    segments : ndarray of int, shape (T,)
        Index into `segment_names` for every frame.
    subject : str
    frame_rate : float
        Frames per second.
    source : str
        Where it came from (file name, generator and seed, ...).
    truth : ndarray of float, shape (T,), optional
        For synthetic data: the reference-time (in [0, 1], progress through the action) of
        every frame, so a matched reference frame can be checked directly.
    signal : ndarray of float, shape (T,), optional
        The signal the segments were cut from (e.g. a marker height), NaN where missing;
        `signal_label` names it with its unit, e.g. 'RANK z (mm)'.
    correct : bool, optional
        Whether the repetition was done right (None where the data do not say).
    missing : ndarray of bool, shape (T, K), optional
        Frames of a joint that carry no measurement (a long dropout held at the nearest
        valid rotation, `rotations.fill_missing`); a cost should leave them out.
    execution : str
        How it was done where the data say so (``correct``, ``too fast``, ``low
        amplitude``, ...); "" otherwise.
    side : str
        The side that led (``left`` / ``right``, `wooedtw.data.sides`); "" if not asked.
    mirrored : bool
        The rotations are the mirror image of the recording (the other side's form).
    """

    id: str
    rotations: np.ndarray
    segments: np.ndarray
    subject: str
    frame_rate: float
    source: str = ""
    truth: np.ndarray | None = field(default=None, compare=False)
    signal: np.ndarray | None = field(default=None, compare=False)
    signal_label: str = field(default="", compare=False)
    correct: bool | None = None
    missing: np.ndarray | None = field(default=None, compare=False)
    execution: str = ""
    side: str = ""
    mirrored: bool = False

    @property
    def n_frames(self) -> int:
        return int(self.rotations.shape[0])


@dataclass(frozen=True)
class Dataset:
    """The recordings of one motor action, sharing skeleton and segment vocabulary.

    `signal` says what the segments were cut from (empty where they came with the data);
    `excluded` lists (recording, reason) of recordings left out because their signal gave
    no segments. `channels` says what each column of the recordings' arrays is
    (`wooedtw.data.channels`: rotations, or vectors such as an inertial unit's triads;
    empty: every column a joint's rotation), and `rest_relative` whether a monitor should
    compare them relative to a rest pose (False for channels that need none)."""

    action: str
    joint_names: tuple[str, ...]
    segment_names: tuple[str, ...]
    recordings: tuple[Recording, ...]
    signal: str = ""
    excluded: tuple[tuple[str, str], ...] = ()
    channels: tuple = ()
    rest_relative: bool = True
    reflection: Reflection | None = None

    def __post_init__(self):
        validate(self)

    def mirror(self) -> Reflection:
        """How these recordings mirror (`wooedtw.data.mirroring`): the source's stated
        reflection, or where it states none, the one estimated from every recording's
        first segment (people start standing, and stand nearly symmetrically).
        ValueError for channels that are not rotations (no reflection is stated for an
        inertial unit's triads)."""
        if self.reflection is not None:
            return self.reflection
        odd = [c.name for c in self.channels if c.kind != "rotation"]
        if odd:
            raise ValueError(f"{self.action}: mirroring is stated for rotations only, "
                             f"not for channel {odd[0]!r} ({len(odd)} channels)")
        standing = [r.rotations[np.asarray(r.segments) == r.segments[0]]
                    for r in self.recordings]
        if not standing:
            raise ValueError(f"{self.action}: no recordings to estimate mirroring from")
        return estimate_reflection(standing, self.joint_names, source=(
            f"estimated from the standing frames of {len(standing)} recordings"))[0]

    def __len__(self) -> int:
        return len(self.recordings)

    def __iter__(self):
        return iter(self.recordings)

    def __getitem__(self, key: str) -> Recording:
        for r in self.recordings:
            if r.id == key:
                return r
        raise KeyError(key)

    @property
    def subjects(self) -> list[str]:
        return sorted({r.subject for r in self.recordings})

    def subset(self, ids: Iterable[str]) -> Dataset:
        keep = set(ids)
        return replace(self, recordings=tuple(r for r in self.recordings if r.id in keep))

    def renamed(self, action: str) -> Dataset:
        return replace(self, action=action)

    @property
    def labelled(self) -> bool:
        """Whether every recording says if it was done right (`Recording.correct`)."""
        return bool(self.recordings) and all(r.correct is not None for r in self.recordings)

    def manifest(self) -> pd.DataFrame:
        table = pd.DataFrame(
            [(r.id, r.subject, r.n_frames, r.frame_rate, r.source) for r in self.recordings],
            columns=MANIFEST_COLUMNS,
        )
        if any(r.correct is not None for r in self.recordings):
            table["correct"] = ["" if r.correct is None else str(r.correct).lower()
                                for r in self.recordings]
        if any(r.execution for r in self.recordings):
            table["execution"] = [r.execution for r in self.recordings]
        if any(r.side for r in self.recordings):
            table["side"] = [r.side for r in self.recordings]
            table["mirrored"] = [str(r.mirrored).lower() for r in self.recordings]
        return table


def validate(ds: Dataset, where: str = "dataset") -> None:
    """Raise ValueError naming the recording and the problem."""
    k = len(ds.joint_names)
    n_seg = len(ds.segment_names)
    if k == 0:
        raise ValueError(f"{where}: no joints")
    if len(set(ds.joint_names)) != k:
        dup = next(j for j in ds.joint_names if list(ds.joint_names).count(j) > 1)
        raise ValueError(f"{where}: joint {dup!r} named twice")
    if n_seg == 0:
        raise ValueError(f"{where}: no segment names")
    if ds.channels and len(ds.channels) != k:
        raise ValueError(f"{where}: {len(ds.channels)} channels for {k} joint names")
    seen = set()
    for r in ds.recordings:
        name = f"{where}: recording {r.id!r}"
        if r.id in seen:
            raise ValueError(f"{name}: duplicate recording id")
        seen.add(r.id)
        rot = r.rotations
        if rot.ndim != 3 or rot.shape[1:] != (k, 4):
            raise ValueError(f"{name}: rotations have shape {rot.shape}, expected (T, {k}, 4)")
        if rot.shape[0] == 0:
            raise ValueError(f"{name}: has no frames")
        if not np.isfinite(rot).all():
            raise ValueError(f"{name}: rotations contain NaN or inf")
        if np.abs(np.linalg.norm(rot, axis=-1) - 1).max() > 1e-6:
            raise ValueError(f"{name}: rotations are not unit quaternions")
        seg = np.asarray(r.segments)
        if seg.shape != (rot.shape[0],):
            raise ValueError(f"{name}: {seg.shape} segment labels for {rot.shape[0]} frames")
        if seg.size and (seg.min() < 0 or seg.max() >= n_seg):
            raise ValueError(f"{name}: segment index outside 0..{n_seg - 1}")
        back = np.flatnonzero(np.diff(seg) < 0)
        if back.size:  # segments are phases in order: never back to an earlier one
            raise ValueError(f"{name}: segments run backwards at frame {back[0] + 1} "
                             f"({ds.segment_names[seg[back[0]]]} -> "
                             f"{ds.segment_names[seg[back[0] + 1]]})")
        if not r.frame_rate > 0:
            raise ValueError(f"{name}: frame rate must be positive, got {r.frame_rate}")
        if r.missing is not None and np.shape(r.missing) != rot.shape[:2]:
            raise ValueError(f"{name}: missing mask has shape {np.shape(r.missing)}, "
                             f"expected {rot.shape[:2]}")


def save(ds: Dataset, folder: str | os.PathLike) -> Path:
    """Write a data set to `folder` atomically (replacing an existing one)."""
    folder = Path(folder)
    with folder_in_place(folder) as tmp:
        (tmp / "recordings").mkdir()
        for r in ds.recordings:
            arrays = dict(rotations=np.asarray(r.rotations, dtype=np.float64),
                          segments=np.asarray(r.segments, dtype=np.int16))
            if r.truth is not None:
                arrays["truth"] = np.asarray(r.truth, dtype=np.float64)
            if r.signal is not None:
                arrays["signal"] = np.asarray(r.signal, dtype=np.float64)
                arrays["signal_label"] = np.asarray(r.signal_label)
            if r.missing is not None and np.any(r.missing):
                arrays["missing"] = np.asarray(r.missing, dtype=bool)
            np.savez_compressed(tmp / "recordings" / f"{r.id}.npz", **arrays)
        meta = dict(format=FORMAT, version=VERSION, action=ds.action,
                    joint_names=list(ds.joint_names), segment_names=list(ds.segment_names))
        if ds.signal:
            meta["segment_signal"] = ds.signal
        if ds.excluded:
            meta["excluded"] = [list(e) for e in ds.excluded]
        if ds.channels:
            meta["channels"] = [c.as_dict() for c in ds.channels]
        if not ds.rest_relative:
            meta["rest_relative"] = False
        if ds.reflection is not None:
            meta["mirror"] = ds.reflection.as_dict()
        (tmp / "dataset.json").write_text(json.dumps(meta, indent=2) + "\n")
        ds.manifest().to_csv(tmp / "manifest.csv", index=False)
    return folder


def load(folder: str | os.PathLike) -> Dataset:
    """Read and validate a data set written by `save`; ValueError names file and problem."""
    folder = Path(folder)
    meta_path = folder / "dataset.json"
    if not meta_path.is_file():
        raise ValueError(f"{meta_path}: missing (not a wooedtw data set folder)")
    meta = read_json(meta_path, "data set description")
    if meta.get("format") != FORMAT:
        raise ValueError(f"{meta_path}: format is {meta.get('format')!r}, expected {FORMAT!r}")
    if meta.get("version") != VERSION:
        raise ValueError(f"{meta_path}: version {meta.get('version')!r}, this reads {VERSION}")
    for key in ("action", "joint_names", "segment_names"):
        if key not in meta:
            raise ValueError(f"{meta_path}: missing key {key!r}")
    for key in ("joint_names", "segment_names"):
        if not (isinstance(meta[key], list) and all(isinstance(x, str) for x in meta[key])):
            raise ValueError(f"{meta_path}: {key} must be a list of names, got "
                             f"{json.dumps(meta[key])[:40]}")
    man_path = folder / "manifest.csv"
    try:
        man = pd.read_csv(man_path, dtype={"recording": str, "subject": str, "source": str,
                                           "execution": str, "side": str, "mirrored": str},
                          keep_default_na=False)
    except FileNotFoundError:
        raise ValueError(f"{man_path}: missing") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError,
            ValueError) as exc:
        raise ValueError(f"{man_path}: not a manifest table ({str(exc).splitlines()[0]})"
                         ) from None
    missing = [c for c in MANIFEST_COLUMNS if c not in man.columns]
    if missing:
        raise ValueError(f"{man_path}: missing columns {missing}")
    recs = []
    for row in man.itertuples(index=False):
        path = folder / "recordings" / f"{row.recording}.npz"
        try:
            with np.load(path) as z:
                rot = z["rotations"]
                seg = z["segments"].astype(np.int64)
                truth = z["truth"] if "truth" in z.files else None
                signal = z["signal"] if "signal" in z.files else None
                label = str(z["signal_label"]) if "signal_label" in z.files else ""
                held = z["missing"].astype(bool) if "missing" in z.files else None
        except FileNotFoundError:
            raise ValueError(f"{path}: missing (listed in {man_path.name})") from None
        except Exception as exc:  # noqa: BLE001  (a corrupt file: numpy's parser raises
            # anything from BadZipFile and zlib.error to SyntaxError in the header)
            raise ValueError(f"{path}: unreadable recording ({type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:120]})") from None
        if rot.shape[0] != row.frames:
            raise ValueError(f"{path}: {rot.shape[0]} frames, manifest says {row.frames}")
        if signal is not None and signal.shape != (rot.shape[0],):
            raise ValueError(f"{path}: signal has shape {signal.shape}, expected "
                             f"({rot.shape[0]},)")
        correct = _correct(getattr(row, "correct", ""), man_path, row.recording)
        recs.append(Recording(str(row.recording), rot, seg, str(row.subject),
                              float(row.frame_rate), str(row.source), truth, signal, label,
                              correct, held, str(getattr(row, "execution", "") or ""),
                              str(getattr(row, "side", "") or ""),
                              str(getattr(row, "mirrored", "")).lower() == "true"))
    try:
        return Dataset(str(meta["action"]), tuple(meta["joint_names"]),
                       tuple(meta["segment_names"]), tuple(recs),
                       str(meta.get("segment_signal", "")),
                       tuple((str(a), str(b)) for a, b in meta.get("excluded", [])),
                       tuple(Channel.from_dict(c, str(meta_path))
                             for c in meta.get("channels") or ()),
                       bool(meta.get("rest_relative", True)),
                       Reflection.from_dict(meta["mirror"], meta["joint_names"],
                                            str(meta_path)) if meta.get("mirror") else None)
    except ValueError as exc:
        raise ValueError(f"{folder}: {exc}") from None


def _correct(value, where, recording) -> bool | None:
    text = str(value).strip().lower()
    if text in ("", "nan", "none"):
        return None
    if text not in ("true", "false"):
        raise ValueError(f"{where}: recording {recording}: correct must be true or false, "
                         f"got {value!r}")
    return text == "true"


def segments_from_starts(starts: Sequence[int], n_frames: int, where: str) -> np.ndarray:
    """Per-frame segment indices from the first frame of each segment (the paper's
    annotation form). Segment k runs from ``starts[k]`` to ``starts[k+1] - 1``."""
    s = [int(v) for v in starts]
    if not s or s[0] != 0:
        raise ValueError(f"{where}: the first segment must start at frame 0, got {s[:1]}")
    if any(b <= a for a, b in zip(s, s[1:], strict=False)):
        raise ValueError(f"{where}: segment starts out of order: {s}")
    if s[-1] >= n_frames:
        raise ValueError(f"{where}: segment start {s[-1]} is past the end ({n_frames} frames)")
    seg = np.zeros(n_frames, dtype=np.int64)
    for k, start in enumerate(s):
        seg[start:] = k
    return seg
