"""Annotated continuous recordings in: segmented repetitions out, and a session with truth.

A continuous recording (the channels of a whole session, (T, C, 4)) and its annotations
(each execution's first and last frame, label and optionally execution type) become:

- the **repetitions**, one `Recording` per execution, for templates, folds and CMA-ES;
  their segments (phases) come from a signal where one fits (a unit's or joint's turn
  angle from the execution's first frame, cut by the same event rule as UI-PRMD's
  signals, `segmenting.phases_from_signal`), or else from the offline alignment to a
  reference execution whose segments came from that signal; each recording says which
  (`Recording.source` ends in ``segments: signal`` or ``segments: alignment``);
- the **session**, a `wooedtw.data.sessions.Session` whose frames carry the truth (the
  execution's action and segment, or idle between executions), for the live metrics.

Nothing here is specific to one sensor: `wooedtw.data.imu` reads the physio-imu layout and
inertial tables, and any source that gives channels and an annotation table works the same.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from ..dtw.alignment import align
from ..dtw.labels import transfer_labels
from .imu import Annotations
from .recording import Recording
from .segmenting import PhaseRule, SegmentationError, phases_from_signal
from .sessions import IDLE, Session


def turn_angle(frames: np.ndarray, channel: int) -> np.ndarray:
    """Degrees one channel (a rotation, or a lifted vector) has turned from its first
    frame, frame by frame: ``2 acos |q_0 . q_t|`` for a rotation, ``acos`` for a vector."""
    q = np.asarray(frames)[:, channel]
    cos = np.clip(np.abs(q @ q[0]), 0.0, 1.0)
    return np.degrees(np.arccos(cos))


def segments_from_signal(signal: np.ndarray, frame_rate: float, where: str,
                         rule: PhaseRule | None = None, min_range: float = 10.0,
                         direction: str = "rise") -> np.ndarray:
    """Five segments of one execution from its signal (`phases_from_signal`), raising
    `SegmentationError` where the signal does not fit (too small, no rest, no return)."""
    return phases_from_signal(signal, frame_rate, rule or PhaseRule(), where, direction,
                              min_range, "deg")


def segments_by_alignment(frames: np.ndarray, reference: Recording,
                          weights: np.ndarray | None = None) -> np.ndarray:
    """An execution's segments from the offline DTW alignment to `reference` (whose
    segments are known): each frame gets the label of the reference frame it matches."""
    path = align(frames, reference.rotations, weights, open_end=False).path
    return transfer_labels(path, np.asarray(reference.segments), len(frames))


def executions(frames: np.ndarray, notes: Annotations, frame_rate: float, subject: str,
               prefix: str, signal: Callable[[int, int], np.ndarray] | None = None,
               rule: PhaseRule | None = None, min_range: float = 10.0,
               reference: Callable[[str, str], Recording | None] | None = None,
               source: str = "", strict: bool = True) -> list[Recording]:
    """One `Recording` per annotated execution of a continuous recording.

    Parameters
    ----------
    frames : ndarray, shape (T, C, 4)
        The recording's channels.
    notes : Annotations
    signal : callable (first, last) -> ndarray, optional
        The segment signal of the execution first..last (degrees from its rest).
    reference : callable (label, execution type) -> Recording or None, optional
        An execution with segments to align to where the signal does not fit.
    prefix : str
        Recording ids are ``<prefix>_<k>`` (k from 0, in time order).
    strict : bool
        Without a fitting signal or a reference: ValueError; else five equal segments
        (``segments: even``), for a template whose own signal does not fit.
    """
    out = []
    for k in range(len(notes.first)):
        a, b = int(notes.first[k]), int(notes.last[k])
        kind = notes.kind[k] if notes.kind else ""
        rid = f"{prefix}_{k:02d}"
        x = frames[a:b + 1]
        seg, how = None, ""
        if signal is not None:
            try:
                seg = segments_from_signal(signal(a, b), frame_rate, rid, rule, min_range)
                how = "signal"
            except SegmentationError:
                seg = None
        if seg is None:
            ref = reference(notes.label[k], kind) if reference is not None else None
            if ref is not None:
                seg = segments_by_alignment(x, ref)
                how = "alignment"
            elif strict:
                raise ValueError(f"{rid}: its segment signal does not fit and there is no "
                                 "reference execution to align it to")
            else:
                seg = np.minimum(np.arange(len(x)) * 5 // len(x), 4)
                how = "even"
        out.append(Recording(rid, np.ascontiguousarray(x), seg, subject, frame_rate,
                             f"{source} frames {a}-{b} segments: {how}",
                             execution=kind, correct=(kind == "correct") if kind else None))
    return out


def session_of(frames: np.ndarray, notes: Annotations, repetitions: Sequence[Recording],
               frame_rate: float, subject: str, actions: Sequence[str]) -> Session:
    """The continuous recording as a `Session`: every frame's action (index into
    `actions`) and segment from the execution it lies in (`repetitions`, in the order of
    `notes`), idle between them (``idle_kind`` 'idle')."""
    n = len(frames)
    action = np.full(n, IDLE, dtype=np.int64)
    repetition = np.full(n, IDLE, dtype=np.int64)
    segment = np.full(n, IDLE, dtype=np.int64)
    kind = np.full(n, "idle", dtype=object)
    for k, r in enumerate(repetitions):
        a, b = int(notes.first[k]), int(notes.last[k])
        if notes.label[k] not in actions:
            raise ValueError(f"{r.id}: label {notes.label[k]!r} is not one of {list(actions)}")
        action[a:b + 1] = list(actions).index(notes.label[k])
        repetition[a:b + 1] = k
        segment[a:b + 1] = r.segments
        kind[a:b + 1] = ""
    return Session(subject, np.asarray(frames), frame_rate, action, repetition, segment,
                   kind.astype(str), tuple(actions), tuple(r.id for r in repetitions),
                   tuple(r.correct for r in repetitions),
                   executions=tuple(r.execution for r in repetitions))


def relabel(recordings: Sequence[Recording], reference: Recording,
            weights: np.ndarray | None = None) -> list[Recording]:
    """The recordings with their segments from the alignment to `reference` (for a set
    whose signal fits none of them)."""
    return [replace(r, segments=segments_by_alignment(r.rotations, reference, weights),
                    source=r.source.replace("segments: signal", "segments: alignment"))
            for r in recordings]
