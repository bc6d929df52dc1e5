"""Real continuous sessions with annotated executions: the monitor against the anchor's
protocols and figures (the physiotherapy data set, `wooedtw.data.physio_imu`).

Protocols, each over every subject's test sessions (one exercise per session, executions
back to back within a block of one type, idle between blocks):

- **own templates** (the anchor's, MTMM-DTW 2014): per subject, one template per
  exercise and execution type from that subject's own template session (24 templates),
  all loaded at once, run over that subject's test sessions;
- **population**: templates and weights from the other subjects only (per exercise and
  type the medoid of their executions; the joint weights of the per-action study's fold
  in which the subject is the test subject);
- **leave one exercise out**: own templates without those of the session's exercise,
  so everything detected is a false alarm.

Figures as the anchor defines them: missed executions (share of true executions with no
detection matching it at IoU >= 0.5), false alarms (share of idle intervals in which an
unmatched detection lies, and unmatched detections per idle minute), exercise
classification (matched detections of the right exercise) and exercise plus execution
type; ours: detection F1, repetition count error per session, onset and end delays, time
per frame.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..data.physio_imu import PhysioSession
from ..data.recording import Dataset
from ..live.detector import detector_weights
from ..live.monitor import Monitor, MonitorConfig
from ..live.template import Template, make_template
from .scoring import choose_reference


def _iou(a0, a1, b0, b1) -> float:
    inter = max(0, min(a1, b1) - max(a0, b0) + 1)
    return inter / ((a1 - a0 + 1) + (b1 - b0 + 1) - inter)


@dataclass
class SessionResult:
    """What the monitor found in one session, against its truth."""

    subject: str
    exercise: str
    truth: pd.DataFrame  # first, last, action, execution
    events: list
    idle: list[tuple[int, int]]
    frame_rate: float
    us_per_frame: float


def run_session(monitor, ps: PhysioSession) -> SessionResult:
    """Feed a session through a (reset) monitor, ending with the repetition in progress."""
    monitor.reset()
    frames = ps.session.stream()
    t0 = time.perf_counter()
    for f in frames:
        monitor.push(f)
    us = (time.perf_counter() - t0) / len(frames) * 1e6
    if hasattr(monitor, "finish"):
        monitor.finish()
    truth = ps.session.intervals()
    return SessionResult(ps.subject, ps.session.actions[0], truth, list(monitor.events),
                         ps.session.idle_intervals(), ps.session.frame_rate, us)


def match(res: SessionResult) -> tuple[pd.DataFrame, list[int]]:
    """One-to-one matches (IoU >= 0.5, best first) of events to true executions, and the
    indices of the unmatched events."""
    truth = res.truth
    pairs = sorted(((_iou(e.first, e.last, r.first, r.last), i, k)
                    for i, e in enumerate(res.events) for k, r in enumerate(truth.itertuples())),
                   reverse=True)
    used_e, used_t, rows = set(), set(), []
    for iou, i, k in pairs:
        if iou < 0.5 or i in used_e or k in used_t:
            continue
        used_e.add(i)
        used_t.add(k)
        e, r = res.events[i], truth.iloc[k]
        rows.append({"subject": res.subject, "exercise": res.exercise,
                     "repetition": int(r.repetition), "execution": r.execution,
                     "detected_action": e.action,
                     "detected_execution": getattr(e, "execution", ""), "iou": iou,
                     "onset_delay_ms": (e.detected - r["first"]) / res.frame_rate * 1e3,
                     "end_delay_ms": (e.reported - r["last"]) / res.frame_rate * 1e3})
    return pd.DataFrame(rows), [i for i in range(len(res.events)) if i not in used_e]


def figures(results: Sequence[SessionResult], known: bool = True) -> dict:
    """The anchor's figures and ours over sessions (`known` False: the sessions'
    exercise has no template, so every detection is a false alarm)."""
    n_true = sum(len(r.truth) for r in results)
    n_events = sum(len(r.events) for r in results)
    matched, idle_hit, idle_n, false, idle_frames, count_err = [], 0, 0, 0, 0, []
    for r in results:
        m, unmatched = match(r) if known else (pd.DataFrame(), list(range(len(r.events))))
        matched.append(m)
        false += len(unmatched)
        idle_n += len(r.idle)
        idle_frames += sum(b - a + 1 for a, b in r.idle)
        for a, b in r.idle:  # an idle interval with an unmatched detection mostly in it
            if any(min(r.events[i].last, b) - max(r.events[i].first, a) + 1
                   > 0.5 * (r.events[i].last - r.events[i].first + 1) for i in unmatched):
                idle_hit += 1
        count_err.append(abs(len(r.events) - len(r.truth)))
    m = pd.concat(matched, ignore_index=True) if any(len(x) for x in matched) else \
        pd.DataFrame(columns=["exercise", "execution", "detected_action",
                              "detected_execution", "onset_delay_ms", "end_delay_ms"])
    rate = results[0].frame_rate if results else 1.0
    tp = len(m)
    out = {"sessions": len(results), "executions": n_true, "detections": n_events,
           "matched": tp,
           "missed_pct": 100 * (1 - tp / n_true) if n_true and known else np.nan,
           "false_alarms_pct_idle_intervals": 100 * idle_hit / idle_n if idle_n else np.nan,
           "false_alarms_per_idle_min": false / (idle_frames / rate / 60) if idle_frames
           else np.nan,
           "false_alarms": false,
           "false_alarms_per_execution": false / n_true if n_true and not known else np.nan,
           "exercise_accuracy_pct": 100 * float((m.detected_action == m.exercise).mean())
           if tp else np.nan,
           "exercise_type_accuracy_pct": 100 * float(
               ((m.detected_action == m.exercise) & (m.detected_execution == m.execution)
                ).mean()) if tp else np.nan,
           "f1": 2 * tp / (n_true + n_events) if known and n_true + n_events else np.nan,
           "count_error_per_session": float(np.mean(count_err)) if count_err else np.nan,
           "onset_delay_ms_median": float(m.onset_delay_ms.median()) if tp else np.nan,
           "end_delay_ms_median": float(m.end_delay_ms.median()) if tp else np.nan,
           "us_per_frame_median": float(np.median([r.us_per_frame for r in results]))}
    return out


def movement_weights(t: Template) -> np.ndarray:
    """Joint weights from how far each channel moves in the template (`detector_weights`
    with uniform weights): what a template without optimised weights follows with."""
    (_, ref, rest, _), = t.variants()[:1]
    return detector_weights(ref, np.ones(len(t.joint_names)), t.still_pose(rest))


def own_templates(templates: Mapping[str, Dataset], subject: str,
                  weights: Mapping[str, np.ndarray] | str | None = "movement"
                  ) -> list[Template]:
    """The subject's own templates: every exercise's template-session executions of that
    subject (one per execution type), with joint weights per exercise, or by how far each
    channel moves in the template (``"movement"``)."""
    out = []
    for action, tm in templates.items():
        k = len(tm.joint_names)
        for r in tm:
            if r.subject != subject:
                continue
            if isinstance(weights, str) or weights is None:
                t = make_template(tm, r.id, np.ones(k), [], action=action)
                if weights == "movement":
                    t = replace(t, weights=movement_weights(t))
            else:
                t = make_template(tm, r.id, weights[action], [], action=action)
            out.append(t)
    return out


def population_templates(datasets: Mapping[str, Dataset], subject: str,
                         weights: Mapping[str, np.ndarray] | None = None) -> list[Template]:
    """Templates from the other subjects: per exercise and execution type the medoid of
    their executions (offline DTW, `study.scoring.choose_reference`), with the exercise's
    joint weights (uniform unless given); each template's cost scale from those
    executions."""
    out = []
    for action, ds in datasets.items():
        k = len(ds.joint_names)
        w = np.ones(k) if weights is None else weights[action]
        others = [r for r in ds if r.subject != subject]
        for kind in sorted({r.execution for r in others}):
            ids = [r.id for r in others if r.execution == kind]
            ref, _ = choose_reference(ds, ids)
            out.append(make_template(ds, ref, w, ids[::3], action=action))
    return out


def run_protocol(sessions: Sequence[PhysioSession],
                 templates_of: Callable[[str, str], list[Template]],
                 config: MonitorConfig | None = None, design: type = Monitor,
                 progress: Callable[[str], None] | None = None,
                 known: bool = True) -> tuple[dict, list[SessionResult]]:
    """Every session through a monitor of `templates_of(subject, exercise)`."""
    cache: dict = {}
    results = []
    for ps in sessions:
        key = (ps.subject, ps.session.actions[0] if not known else "")
        if key not in cache:
            cache[key] = design(templates_of(*key), config or MonitorConfig())
        results.append(run_session(cache[key], ps))
        if progress is not None:
            progress(f"{ps.subject} {ps.session.actions[0]}: {len(results[-1].events)} "
                     f"events for {len(results[-1].truth)} executions")
    return figures(results, known), results


def with_factor(templates: Sequence[Template], factor: float) -> list[Template]:
    return [replace(t, onset_factor=factor) for t in templates]
