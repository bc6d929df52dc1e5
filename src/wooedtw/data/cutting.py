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

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from ..dtw.alignment import align
from ..dtw.labels import transfer_labels
from .annotations import Annotations
from .recording import Dataset, Recording
from .rotations import fill_missing
from .segmenting import PhaseRule, SegmentationError, phases_from_signal
from .sessions import IDLE, Session

#: the five segments an execution's signal is cut into (the event rule's)
SEGMENTS = ("rest", "moving out", "held", "moving back", "rest again")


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


# --------------------------------------------------------------------------- any format


def turning_channel(frames_of: Sequence[np.ndarray]) -> int:
    """The channel that turns most in these executions (each (T, C, 4)): the largest
    median over executions of its largest turn from the execution's first frame."""
    peaks = np.array([[turn_angle(x, c).max() for c in range(x.shape[1])] for x in frames_of])
    return int(np.argmax(np.nanmedian(peaks, axis=0)))


def cut(takes: Sequence, notes: Mapping[str, Annotations], rule: PhaseRule | None = None,
        min_range: float = 5.0, signals: Mapping | None = None,
        progress: Callable[[str], None] | None = None, max_gap: int = 30
        ) -> tuple[dict[str, Dataset], dict[str, Session]]:
    """The executions and sessions of annotated takes (`wooedtw.data.takes.Take`), of any
    format.

    Parameters
    ----------
    takes : sequence of Take
        The same channels in each.
    notes : mapping of take id -> Annotations
        A take without annotations is left out.
    rule, min_range
        The event rule cutting an execution's segment signal into five segments, and the
        smallest excursion that is movement (degrees for the default signal).
    signals : mapping of label -> SegmentSignal, optional
        A label's segment signal from the takes' positions (e.g. a knee's height for a
        knee raise); by default the turn (degrees from the execution's first frame) of
        the channel that turns most in that label's executions.
    max_gap : int
        Samples not measured inside an execution are interpolated over runs up to this
        long, held at the nearest measured one over longer runs; either way marked in
        `Recording.missing`.

    Returns
    -------
    datasets : dict of label -> Dataset
        Per label its executions, one `Recording` each, ids ``<take>_<k>`` (k from 0 in
        time order within the take), with execution type and side; their segments from
        the signal, else from the alignment to an execution of the same label (and type)
        whose signal fitted, else five equal ones (``Recording.source`` says which).
    sessions : dict of take id -> Session
        Every annotated take with its frame truth (idle between executions).
    """
    rule = rule or PhaseRule(baseline_s=0.12)
    signals = dict(signals or {})
    used = [t for t in takes if t.id in notes]
    if not used:
        raise ValueError("annotations: no recording read has any")
    first = used[0]
    for t in used:
        if t.joint_names != first.joint_names:
            raise ValueError(f"{t.source}: its channels {list(t.joint_names)[:4]}... are not "
                             f"those of {first.source}")
    labels = sorted({lab for t in used for lab in notes[t.id].label})
    channel = {}
    for label in labels:
        if label in signals:
            continue
        frames_of = [np.nan_to_num(t.frames[a:b + 1]) for t in used
                     for a, b, lab in zip(notes[t.id].first, notes[t.id].last,
                                          notes[t.id].label, strict=True) if lab == label]
        channel[label] = turning_channel(frames_of)

    def signal_for(t, label):
        if label in signals:
            sig = signals[label]
            sides = [sig, sig.mirrored(t.position_names or t.angle_names)] \
                if sig.side == "either" else [sig]

            def values(a, b):  # with side 'either': the side that moves more
                zeros = np.zeros((b - a + 1, 0, 3))
                got = [s.extract(t.angles[a:b + 1] if t.angles is not None else zeros,
                                 t.positions[a:b + 1] if t.positions is not None else zeros,
                                 t.angle_names, t.position_names) for s in sides]
                spans = [np.nanmax(g) - np.nanmin(g) if np.isfinite(g).any() else -1.0
                         for g in got]
                return got[int(np.argmax(spans))]
            return values
        c = channel[label]
        return lambda a, b: turn_angle(np.nan_to_num(t.frames[a:b + 1]), c)

    direction = {lab: (signals[lab].direction if lab in signals and
                       signals[lab].direction != "auto" else "rise") for lab in labels}
    # first pass: the executions whose signal fits, as references for the others
    fitted: dict[tuple[str, str], Recording] = {}
    per_take: dict[str, list[Recording]] = {}
    for t in used:
        n = notes[t.id]
        out = []
        for k in range(len(n)):
            a, b, label = int(n.first[k]), int(n.last[k]), n.label[k]
            kind = n.kind[k] if n.kind else ""
            rid = f"{t.id}_{k:03d}"
            # a sample not measured (an empty cell, a marker lost) is interpolated over
            # short runs and held over long ones, and marked missing (a cost leaves it out)
            x, held = fill_missing(t.frames[a:b + 1], max_gap)
            try:
                seg = phases_from_signal(signal_for(t, label)(a, b), t.frame_rate, rule, rid,
                                         direction[label], signals[label].smallest_range
                                         if label in signals else min_range,
                                         signals[label].unit if label in signals else "deg")
                how = "signal"
            except SegmentationError:
                seg, how = None, ""
            rec = Recording(rid, np.ascontiguousarray(x), seg if seg is not None else
                            np.zeros(len(x), dtype=np.int64), t.subject, t.frame_rate,
                            f"{t.source} frames {a}-{b} segments: {how or 'pending'}",
                            execution=kind, correct=(kind == "correct") if kind else None,
                            missing=held if held.any() else None,
                            side=n.side[k] if n.side else "")
            if how and fitted.get((label, kind)) is None:
                fitted[(label, kind)] = rec
            if how and fitted.get((label, "")) is None:
                fitted[(label, "")] = rec
            out.append(rec)
        per_take[t.id] = out
    datasets_recs: dict[str, list[Recording]] = {lab: [] for lab in labels}
    sessions = {}
    for t in used:
        n = notes[t.id]
        done = []
        for k, rec in enumerate(per_take[t.id]):
            label = n.label[k]
            if rec.source.endswith("pending"):
                ref = fitted.get((label, rec.execution)) or fitted.get((label, ""))
                if ref is not None:
                    rec = replace(rec, segments=segments_by_alignment(rec.rotations, ref),
                                  source=rec.source.replace("pending", "alignment"))
                else:
                    m = rec.n_frames
                    rec = replace(rec, segments=np.minimum(np.arange(m) * 5 // m, 4),
                                  source=rec.source.replace("pending", "even"))
            done.append(rec)
            datasets_recs[label].append(rec)
        missing = ~np.isfinite(t.frames).all(axis=2)
        whole = fill_missing(t.frames, max_gap)[0] if missing.any() else t.frames
        sess = session_of(whole, n, done, t.frame_rate, t.subject, labels)
        if missing.any():  # the stream sends those samples as not measured (NaN)
            sess = replace(sess, missing=missing)
        sessions[t.id] = sess
        if progress is not None:
            how = [r.source.rsplit(" ", 1)[-1] for r in done]
            progress(f"{t.id}: {len(done)} executions ({how.count('signal')} segmented by "
                     f"their signal, {how.count('alignment')} by alignment, "
                     f"{how.count('even')} evenly)")
    names = first.joint_names
    datasets = {}
    for label in labels:
        sig = (signals[label].describe() if label in signals
               else f"turn of {names[channel[label]]} (deg)")
        datasets[label] = Dataset(label, names, SEGMENTS, tuple(datasets_recs[label]), sig,
                                  channels=tuple(first.channels),
                                  rest_relative=first.rest_relative,
                                  reflection=first.reflection)
    return datasets, sessions

