"""What a monitor does with movements no template is of, in sessions that hold several
exercises one after another (`wooedtw.study.recordings`).

Two kinds of such movement:

- **an exercise left out**: the monitor runs without one exercise's templates over the
  sessions that hold it (`left_out_figures`). MTMM-DTW's protocol has one exercise per
  session, so every detection is a false alarm; here the session's other exercises keep
  their templates, so a false alarm is a detection matching (IoU >= 0.5) no execution
  of an action that has templates, counted per execution of the exercise left out.
  Detections overlapping one of its executions are counted apart: those are the
  templates firing on the foreign movement itself;
- **labelled movements without templates** (`unknown_movements`): segments of the
  annotation that no template is of (CMU subject 13's twists, arm circles, toe touches,
  jogging). A false alarm is said to lie in the labelled segment holding most of its
  frames (`segment_of`); those lying in segments of labels without templates are false
  alarms on unknown movement, counted per session and per minute of it, with the
  templates that fired.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Collection, Mapping, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd

from .physio_sessions import SessionResult, figures, match

#: the columns of `segments` tables: 0-based frames of the session, last inclusive
SEGMENT_COLUMNS = ("recording", "label", "first", "last")


def study_figures(results: Sequence[SessionResult]) -> dict:
    """`physio_sessions.figures` of every session's truth, the exercise-and-type figure
    NaN where the sessions name no execution types (it would repeat the exercise
    figure)."""
    fig = figures(results)
    if not any((r.truth.execution != "").any() for r in results):
        fig["exercise_type_accuracy_pct"] = np.nan
    return fig


def restricted(result: SessionResult, actions: Collection[str]) -> SessionResult:
    """The result with only the executions of `actions` (those its templates are of) in
    its truth; the others' frames are no idle interval either: a movement, just none
    the templates are of."""
    keep = result.truth[result.truth.action.isin(list(actions))].reset_index(drop=True)
    return replace(result, truth=keep)


def overlapping(result: SessionResult, action: str) -> int:
    """Detections overlapping (by a frame or more) an execution of `action`."""
    mine = result.truth[result.truth.action == action]
    return sum(any(min(e.last, x.last) >= max(e.first, x.first) for x in mine.itertuples())
               for e in result.events)


def left_out_figures(results: Sequence[SessionResult], left_out: str,
                     kept: Collection[str]) -> dict:
    """Figures of runs with the templates of `kept` only over sessions holding
    `left_out`: its executions, the detections overlapping them (and per execution), and
    the false alarms (detections matching no execution of `kept`, anywhere in the
    session; and per execution of `left_out`, MTMM-DTW's leave-one-exercise-out
    figure)."""
    n = sum(int((r.truth.action == left_out).sum()) for r in results)
    hits = sum(overlapping(r, left_out) for r in results)
    false = sum(len(match(restricted(r, kept))[1]) for r in results)
    return {"sessions": len(results), "executions": n, "detections": hits,
            "detections_per_execution": hits / n if n else np.nan,
            "false_alarms": false, "false_alarms_per_execution": false / n if n else np.nan}


#: what `pooled_figures` adds to the figures: the detections on the executions left out
POOLED_COLUMNS = ("left_out_executions", "left_out_detections",
                  "left_out_detections_per_execution")


def pooled_figures(runs: Sequence[tuple[str, Collection[str], Sequence[SessionResult]]]
                   ) -> dict:
    """MTMM-DTW's figures (`physio_sessions.figures`) over leave-one-out runs, each
    (action left out, actions kept, results): every session's truth restricted to the
    actions kept (`restricted`), ``false_alarms_per_execution`` per execution of the
    actions left out, and `left_out_figures` pooled (``left_out_executions``,
    ``left_out_detections``, ``left_out_detections_per_execution``)."""
    fig = study_figures([restricted(r, kept) for _, kept, res in runs for r in res])
    parts = [left_out_figures(res, a, kept) for a, kept, res in runs]
    n = sum(p["executions"] for p in parts)
    hits = sum(p["detections"] for p in parts)
    fig["false_alarms_per_execution"] = fig["false_alarms"] / n if n else np.nan
    fig |= {"left_out_executions": n, "left_out_detections": hits,
            "left_out_detections_per_execution": hits / n if n else np.nan}
    return fig


#: the columns `left_out_figures` gives (and `pooled_row`), after the action left out
LEFT_OUT_COLUMNS = ("sessions", "executions", "detections", "detections_per_execution",
                    "false_alarms", "false_alarms_per_execution")


def pooled_row(pooled: Mapping) -> dict:
    """`pooled_figures` as a row of `left_out_figures` (`LEFT_OUT_COLUMNS`): of the
    executions left out, the detections on them, the false alarms."""
    return {"sessions": pooled["sessions"], "executions": pooled["left_out_executions"],
            "detections": pooled["left_out_detections"],
            "detections_per_execution": pooled["left_out_detections_per_execution"],
            "false_alarms": pooled["false_alarms"],
            "false_alarms_per_execution": pooled["false_alarms_per_execution"]}


def segment_of(event, segments: pd.DataFrame) -> str:
    """The label of the segment (of one session: first, last, label) holding most of
    the event's frames; "" where none holds any."""
    if not len(segments):
        return ""
    inside = (np.minimum(segments["last"].to_numpy(), event.last)
              - np.maximum(segments["first"].to_numpy(), event.first) + 1)
    k = int(np.argmax(inside))
    return str(segments["label"].iloc[k]) if inside[k] > 0 else ""


def check_segments(segments: pd.DataFrame, where: str) -> pd.DataFrame:
    """A segment table with `SEGMENT_COLUMNS` (ValueError naming `where` otherwise)."""
    missing = [c for c in SEGMENT_COLUMNS if c not in segments.columns]
    if missing:
        raise ValueError(f"{where}: no column {missing[0]!r} (need "
                         f"{', '.join(SEGMENT_COLUMNS)})")
    out = segments[list(SEGMENT_COLUMNS)].copy()
    out["recording"] = out["recording"].astype(str)
    out["label"] = out["label"].astype(str)
    return out


def unknown_movements(results: Sequence[SessionResult], segments: pd.DataFrame,
                      known: Collection[str]) -> pd.DataFrame:
    """False alarms on labelled movements no template is of: one row per such label met
    in the sessions, and one pooled (``movement`` ``all``).

    Parameters
    ----------
    results : sequence of SessionResult
        One run's sessions (their ``session`` the recording id of `segments`).
    segments : DataFrame
        Labelled segments (`SEGMENT_COLUMNS`; frames of the session, last inclusive).
    known : collection of str
        The actions the run's templates are of; every other label is unknown movement.

    Returns
    -------
    DataFrame
        movement, sessions (holding it; all for the pooled row), minutes of it,
        false_alarms (unmatched detections lying mostly in it, `segment_of`), per session,
        per minute, and ``fired``: which templates' actions fired, with counts."""
    minutes: Counter = Counter()
    held: dict[str, set] = {}
    alarms: Counter = Counter()
    fired: dict[str, Counter] = {}
    for r in results:
        mine = segments[segments.recording == r.session]
        unknown = mine[~mine.label.isin(list(known))]
        for lab, g in unknown.groupby("label"):
            minutes[lab] += float((g["last"] - g["first"] + 1).sum()) / r.frame_rate / 60
            held.setdefault(lab, set()).add(r.session)
        _, unmatched = match(r)
        for i in unmatched:
            lab = segment_of(r.events[i], mine)
            if lab in held and r.session in held[lab]:
                alarms[lab] += 1
                fired.setdefault(lab, Counter())[r.events[i].action] += 1
    rows = []

    def row(name, n_sessions, mins, n, by):
        rows.append({"movement": name, "sessions": n_sessions, "minutes": mins,
                     "false_alarms": n,
                     "false_alarms_per_session": n / n_sessions if n_sessions else np.nan,
                     "false_alarms_per_min": n / mins if mins else np.nan,
                     "fired": "; ".join(f"{a} {k}" for a, k in sorted(by.items()))})

    for lab in sorted(held):
        row(lab, len(held[lab]), minutes[lab], alarms[lab], fired.get(lab, Counter()))
    every = sum(fired.values(), Counter())
    row("all", len(results), sum(minutes.values()), sum(alarms.values()), every)
    return pd.DataFrame(rows)
