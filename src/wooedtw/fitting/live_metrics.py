"""How well a monitor does on a session with known truth.

- **Detection**: a detected repetition matches a true one one-to-one when their frame
  intervals overlap with IoU >= 0.5 (best IoU first); precision, recall, F1; false alarms
  (unmatched detections) per minute of idle.
- **Action accuracy** on matched repetitions.
- **Delays** in ms: onset = frame the monitor said a repetition began minus the true
  movement onset (the first frame of the repetition's second segment: its first segment is
  rest, which no causal monitor can tell from idle) and, for the record, minus the true
  first frame; end = frame the monitor reported the end minus the true last frame.
- **Correctness** (with assessors): of matched repetitions, the share whose verdict
  (correct or not) is right, and the balanced accuracy over correct and incorrect ones.
- **Label agreement**: share of session frames whose label (idle, or action and segment)
  the monitor gave right, live (what it said at that frame); for the true-start ceiling, the
  same aligner told each repetition's true first and last frame. The ceiling is told that
  a repetition's rest lead-in (its first segment, standing still) belongs to it, which no
  causal monitor can see; `label_agreement_movement` scores both without those frames.
  `label_agreement_final` scores the labels as known once each repetition has ended
  (`final_labels`: idle but for the reported repetitions, each labelled by its event's
  action and final alignment), against the ceiling's final alignments: what a session's
  record holds, where the live labels are what a person saw as it happened.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from ..data.sessions import IDLE, Session
from ..dtw.online import OnlineAligner
from ..live.monitor import frame_matches
from ..live.template import relative, rest_pose


def run(monitor, session: Session) -> tuple[np.ndarray, np.ndarray, list, float]:
    """Feed a session through a (reset) monitor: live labels (action index into the
    session's actions or IDLE, segment index or IDLE), the events, and microseconds per
    frame."""
    monitor.reset()
    names = {t.action: i for i, t in enumerate(monitor.templates)}
    seg_index = [{n: k for k, n in enumerate(t.segment_names)} for t in monitor.templates]
    to_session = {t.action: (session.actions.index(t.action) if t.action in session.actions
                             else -2) for t in monitor.templates}
    action = np.full(session.n_frames, IDLE)
    segment = np.full(session.n_frames, IDLE)
    frames = session.stream()
    t0 = time.perf_counter()
    outs = [monitor.push(f) for f in frames]
    us = (time.perf_counter() - t0) / session.n_frames * 1e6
    for o in outs:
        if o.state == "active":
            action[o.frame] = to_session[o.action]
            segment[o.frame] = seg_index[names[o.action]][o.segment]
    return action, segment, list(monitor.events), us


def ceiling(templates, session: Session, final: bool = False
            ) -> tuple[np.ndarray, np.ndarray]:
    """Live labels of the same aligner told every repetition's true first and last frame
    (and its action; of a template's two sides, the one that fits better); with `final`,
    each repetition labelled by its alignment once complete (`final_labels`' ceiling)."""
    by_action = {t.action: t for t in templates}
    action = np.full(session.n_frames, IDLE)
    segment = np.full(session.n_frames, IDLE)
    for row in session.intervals().itertuples():
        t = by_action[row.action]
        frames = session.frames[row.first:row.last + 1]
        rel = relative(rest_pose(frames[: max(2, int(0.25 * session.frame_rate))]), frames)
        rel = t.with_turning(rel)  # the frames as the follower compares them
        best = None
        for ref, w in t.follower_variants():
            al = OnlineAligner(ref, w, path_weighting=t.path_weighting)
            est = np.array([al.push(f) for f in rel])
            a = al.alignment()
            if final:
                est = frame_matches(a.path)
            if best is None or a.cost < best[0]:
                best = (a.cost, est)
        action[row.first:row.last + 1] = session.actions.index(row.action)
        segment[row.first:row.last + 1] = np.asarray(t.segments)[best[1]]
    return action, segment


def final_labels(templates, session: Session, events) -> tuple[np.ndarray, np.ndarray]:
    """The session's labels as the monitor knows them once each repetition has ended:
    idle, but for every reported repetition's frames first..last, labelled with its
    action and the segment of the reference frame its final alignment matches
    (`Repetition.reference_frames`; an event without them, as plain SPRING's, gets its
    action and no segment)."""
    segments = {t.action: np.asarray(t.segments) for t in templates}
    action = np.full(session.n_frames, IDLE)
    segment = np.full(session.n_frames, IDLE)
    for e in events:
        last = min(e.last, session.n_frames - 1)
        action[e.first:last + 1] = (session.actions.index(e.action)
                                    if e.action in session.actions else -2)
        if e.reference_frames:
            segment[e.first:last + 1] = segments[e.action][
                np.asarray(e.reference_frames)[: last - e.first + 1]]
    return action, segment


def interval_iou(a0, a1, b0, b1) -> float:
    """Intersection over union of the frame intervals a0..a1 and b0..b1 (inclusive)."""
    inter = max(0, min(a1, b1) - max(a0, b0) + 1)
    return inter / ((a1 - a0 + 1) + (b1 - b0 + 1) - inter)


def one_to_one(events, truth: pd.DataFrame, min_iou: float = 0.5) -> list[tuple]:
    """One-to-one matches of events to the true intervals of `truth` (columns first,
    last), best IoU first: (IoU, event index, truth row) for each pair at `min_iou` or
    above."""
    pairs = sorted(((interval_iou(e.first, e.last, r.first, r.last), i, k)
                    for i, e in enumerate(events) for k, r in enumerate(truth.itertuples())),
                   reverse=True)
    used_e, used_t, out = set(), set(), []
    for iou, i, k in pairs:
        if iou < min_iou or i in used_e or k in used_t:
            continue
        used_e.add(i)
        used_t.add(k)
        out.append((iou, i, k))
    return out


def match(session: Session, events) -> tuple[pd.DataFrame, int]:
    """One-to-one matches (IoU >= 0.5, best first) of events to true repetitions: a table
    of matched pairs and the number of unmatched events (false alarms)."""
    truth = session.intervals()
    pairs = one_to_one(events, truth)
    rows = []
    for iou, i, k in pairs:
        e, r = events[i], truth.iloc[k]
        onset = movement_onset(session, r["first"], r["last"])
        verdict = getattr(e, "verdict", None)
        rows.append({"repetition": int(r.repetition), "action": r.action,
                     "detected_action": e.action, "side": e.side, "iou": iou,
                     "correct": r.correct,
                     "judged_correct": verdict["correct"] if verdict else None,
                     "onset_delay_ms": (e.detected - onset) / session.frame_rate * 1e3,
                     "first_delay_ms": (e.detected - r["first"]) / session.frame_rate * 1e3,
                     "end_delay_ms": (e.reported - r["last"]) / session.frame_rate * 1e3})
    return pd.DataFrame(rows), len(events) - len(pairs)


def score(session: Session, action, segment, events) -> dict:
    """Every figure of the module docstring for one session."""
    matched, false_alarms = match(session, events)
    n_true = len(session.recordings)
    tp = len(matched)
    precision = tp / len(events) if events else 0.0
    recall = tp / n_true if n_true else 0.0
    f1 = 2 * precision * recall / (precision + recall) if tp else 0.0
    idle_min = np.sum(session.action == IDLE) / session.frame_rate / 60
    return {"subject": session.subject, "repetitions": n_true, "detections": len(events),
            "matched": tp, "precision": precision, "recall": recall, "f1": f1,
            "false_alarms": false_alarms, "idle_min": idle_min,
            "false_alarms_per_idle_min": false_alarms / idle_min if idle_min else np.nan,
            "action_accuracy": float((matched.action == matched.detected_action).mean())
            if tp else np.nan,
            "onset_delay_ms": float(matched.onset_delay_ms.median()) if tp else np.nan,
            "end_delay_ms": float(matched.end_delay_ms.median()) if tp else np.nan,
            "label_agreement": agreement(session, action, segment),
            "label_agreement_movement": agreement(session, action, segment, movement=True),
            **correctness(matched)}


def movement_onset(session: Session, first: int, last: int) -> int:
    """The first frame of the repetition first..last past its first segment (its rest)."""
    seg = session.segment[first:last + 1]
    return first + int(np.argmax(seg != seg[0]))


def rest_lead(session: Session) -> np.ndarray:
    """Frames of each repetition's first segment (its rest before the movement): standing
    as in idle, so no causal monitor can tell them from it."""
    lead = np.zeros(session.n_frames, dtype=bool)
    for r in session.intervals().itertuples():
        lead[r.first:movement_onset(session, r.first, r.last)] = True
    return lead


def agreement(session: Session, action, segment, movement: bool = False) -> float:
    """Share of frames whose label (idle, or action and segment) is right; with
    `movement`, of the frames other than the repetitions' rest lead-ins (`rest_lead`)."""
    right = (action == session.action) & ((segment == session.segment)
                                          | (session.action == IDLE))
    return float(np.mean(right[~rest_lead(session)] if movement else right))


def correctness(matched: pd.DataFrame) -> dict:
    """Of matched repetitions with a truth and a verdict: how many were judged right
    (accuracy), and the mean of the shares of correct and of incorrect ones judged right
    (balanced accuracy); NaN where there are none."""
    if matched.empty or "judged_correct" not in matched:
        return {"judged": 0, "correctness_accuracy": np.nan,
                "correctness_balanced_accuracy": np.nan}
    m = matched[matched.correct.notna() & matched.judged_correct.notna()]
    if m.empty:
        return {"judged": 0, "correctness_accuracy": np.nan,
                "correctness_balanced_accuracy": np.nan}
    truth, said = m.correct.astype(bool), m.judged_correct.astype(bool)
    right = truth == said
    shares = [right[truth == v].mean() for v in (True, False) if (truth == v).any()]
    return {"judged": len(m), "correctness_accuracy": float(right.mean()),
            "correctness_balanced_accuracy": float(np.mean(shares))}
