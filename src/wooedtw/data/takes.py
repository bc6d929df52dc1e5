"""Takes: whole recordings as a reader gives them, before anything is cut from them.

A **take** is one continuous recording of one person: the aligner's channels of every
frame (rotations, or lifted vectors such as an inertial unit's triads; `channels` says
which), at one frame rate, with what a segment signal or a "what moves" table can read
beside them (marker or bone positions in mm, angle outputs in degrees, an inertial unit's
raw triads). Every reader of `wooedtw.data.readers` gives takes; an annotation table
(`wooedtw.data.annotations`) says where in them the executions are, and
`wooedtw.data.cutting.cut` makes of the two the executions (a `Dataset` per label)
and the sessions with frame truth (`wooedtw.data.sessions.Session`). A format whose
files hold one repetition each (UI-PRMD, a folder of C3D trials) gives one take per file.

Take ids are unique across ingests: ``<subject>_<file>`` (the file's path below the
folder read, without suffix, '/' as '_'; the subject not repeated where the name starts
with it), so executions cut from takes of two ingests never collide.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .channels import Channel, rotation_channels
from .mirroring import Reflection

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def take_id(subject: str, relative: str | Path) -> str:
    """The id of the take of file `relative` (its path below the folder read) of
    `subject`: ``<subject>_<path without suffix, '/' as '_'>``, the subject left out
    where the name already starts with it; characters other than letters, digits, '.',
    '_' and '-' become '_' (the id names files)."""
    stem = Path(relative).with_suffix("").as_posix().replace("/", "_")
    while Path(stem).suffix.lower() in (".txt", ".csv", ".c3d", ".amc", ".bvh", ".npy",
                                        ".npz", ".jsonl", ".ndjson", ".xz", ".gz"):
        stem = Path(stem).with_suffix("").as_posix()  # rec.csv.gz: rec
    stem = _UNSAFE.sub("_", stem).strip("_") or "take"
    subject = _UNSAFE.sub("_", str(subject)).strip("_")
    if not subject or stem == subject or stem.startswith(f"{subject}_"):
        return stem
    return f"{subject}_{stem}"


@dataclass(frozen=True)
class Take:
    """One whole recording (see the module docstring).

    Attributes
    ----------
    id : str
        Unique across ingests (`take_id`).
    subject : str
    frames : ndarray, shape (T, C, 4)
        The aligner's channels per frame; NaN where a channel was not measured.
    frame_rate : float
    joint_names : tuple of str
        One name per channel.
    channels : tuple of Channel
        What each channel is (empty: every one a joint's rotation).
    source : str
        The file (or files) it came from.
    reflection : Reflection, optional
        How its joints mirror, where the format states it.
    rest_relative : bool
        Whether a monitor compares its channels relative to a rest pose (False for an
        inertial unit's triads, which need none).
    positions, position_names : ndarray (T, P, 3) and tuple of str, optional
        Marker or bone positions in mm, for segment signals and "what moves".
    angles, angle_names : ndarray (T, A, 3) and tuple of str, optional
        Angle outputs in degrees (UI-PRMD's, C3D model outputs).
    angle_components : str
        The names of the three angle components (``"YXZ"``, ``"123"``).
    raw : dict, optional
        Other triads a "what moves" table reads: kind -> (values (T, N, 3), names, unit)
        (an inertial unit's acc and gyr).
    times : ndarray, shape (T,), optional
        Each frame's time stamp in seconds from the first, where the file has them (they
        may jitter): annotations in seconds go by them.
    """

    id: str
    subject: str
    frames: np.ndarray
    frame_rate: float
    joint_names: tuple[str, ...]
    channels: tuple[Channel, ...] = ()
    source: str = ""
    reflection: Reflection | None = None
    rest_relative: bool = True
    positions: np.ndarray | None = field(default=None, repr=False)
    position_names: tuple[str, ...] = ()
    angles: np.ndarray | None = field(default=None, repr=False)
    angle_names: tuple[str, ...] = ()
    angle_components: str = "123"
    raw: dict = field(default_factory=dict, repr=False)
    times: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        f = np.asarray(self.frames)
        where = f"{self.source or self.id}"
        if f.ndim != 3 or f.shape[2] != 4 or f.shape[1] != len(self.joint_names):
            raise ValueError(f"{where}: channels have shape {f.shape}, expected (T, "
                             f"{len(self.joint_names)}, 4)")
        if f.shape[0] == 0:
            raise ValueError(f"{where}: no frames")
        if not (np.isfinite(self.frame_rate) and 0 < self.frame_rate <= 100_000):
            raise ValueError(f"{where}: frame rate {self.frame_rate!r} is not a positive "
                             "number up to 100000")
        if self.channels and len(self.channels) != len(self.joint_names):
            raise ValueError(f"{where}: {len(self.channels)} channels for "
                             f"{len(self.joint_names)} names")

    @property
    def n_frames(self) -> int:
        return int(self.frames.shape[0])

    def selected(self, names) -> Take:
        """The take with only the channels `names`, in that order (ValueError naming an
        unknown one)."""
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            raise ValueError(f"{self.source or self.id}: no channel {unknown[0]!r} (joints; "
                             f"it has {', '.join(self.joint_names[:8])}"
                             f"{' ...' if len(self.joint_names) > 8 else ''})")
        idx = [self.joint_names.index(n) for n in names]
        chans = tuple(self.channels[i] for i in idx) if self.channels else ()
        refl = self.reflection.subset(tuple(names)) if self.reflection is not None else None
        return replace(self, frames=self.frames[:, idx], joint_names=tuple(names),
                       channels=chans, reflection=refl)

    def channel_list(self) -> tuple[Channel, ...]:
        return self.channels or rotation_channels(self.joint_names)

    def tables(self) -> dict:
        """What a "what moves" table reads of this take (`wooedtw.data.info
        .movement_ranges`): per kind (``marker``, ``angle``, and raw triads such as
        ``acc``) the values (T, N, 3), their names, the component names and the unit."""
        out = {}
        if self.positions is not None and self.position_names:
            out["marker"] = (self.positions, self.position_names, "xyz", "mm")
        if self.angles is not None and self.angle_names:
            out["angle"] = (self.angles, self.angle_names, self.angle_components, "deg")
        for kind, (values, names, unit) in self.raw.items():
            out[kind] = (values, names, "xyz", unit)
        return out
