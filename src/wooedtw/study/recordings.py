"""The continuous study on anyone's own recordings: any format, any annotation table.

The recordings come in by `wooedtw.data.annotated_takes` (executions per label, sessions with
frame truth; ``wooedtw ingest --annotations`` or the workflow's ``continuous.source``).
Templates come from named recordings (`Protocol.templates`), as a user makes them with
``wooedtw templates-from`` (`wooedtw.live.own`), and every other session of the same
subject is followed by the monitor with its defaults:

- **own templates**: per template recording, the templates of its executions
  (`Protocol.use`, `weights`, `mirror`), run on the same subject's other sessions;
- **leave one exercise out**: per action, the templates of every other action only
  (made from their executions alone: nothing of the action left out enters a template,
  weight or cost scale), over the sessions that hold that action; a false alarm is a
  detection matching no execution of the actions kept, counted per execution of the
  action left out (MTMM-DTW's figure: in its sessions of one exercise, every
  detection), and the detections overlapping its executions apart
  (`wooedtw.study.open_set_figures`);
- **leave one exercise out, same body part** (`run_study`'s `body_parts`): the same with
  the templates of the actions moving the same body part only, the confusable ones;
- **population** (where there are several subjects): the templates of the other subjects'
  template recordings;
- **SPRING only**: the same templates with uniform weights in a plain multi-template
  SPRING (`SpringMonitor`), its threshold the monitor's default.

Figures per protocol and per action: repetitions found (true executions matched one to
one by a detection of IoU >= 0.5, of any action) and of the right action, detections,
false alarms (detections matching no execution) per session, F1, time per frame; and
the physiotherapy study's (`wooedtw.study.physio_sessions.figures`): missed executions,
false alarms per idle interval (every frame outside a true execution is idle, movements
no template is of included) and per idle minute, exercise and exercise plus type
classification, count error per session, onset and end delays. Where labelled segments
are given, the false alarms lying in segments of labels no template is of, per session
and per minute of such movement, with the templates that fired.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.annotated_takes import read_annotated, write_annotated
from ..data.annotations import AnnotationFormat, annotations_of, read_table, split_by_recording
from ..data.files import atomic_write_csv
from ..data.readers import ReadOptions, reader
from ..data.readers.physio_imu import PhysioSession
from ..data.recording import Dataset
from ..data.repetitions import RepetitionRule, split_segments
from ..data.segmenting import SegmentSignal
from ..data.sessions import load_session
from ..live.monitor import Monitor, MonitorConfig, SpringMonitor
from ..live.own import WEIGHT_RULES, execution_sets, own_templates
from .open_set_figures import (
    LEFT_OUT_COLUMNS,
    SEGMENT_COLUMNS,
    check_segments,
    left_out_figures,
    pooled_figures,
    pooled_row,
    restricted,
    segment_of,
    study_figures,
    unknown_movements,
)
from .physio_sessions import SessionResult, match, run_session


@dataclass(frozen=True)
class Protocol:
    """How templates are made in the study (config keys of ``continuous.protocol``).

    Attributes
    ----------
    templates : tuple of str
        The recordings templates come from, one run each (its subject's other sessions
        are the test); empty: each subject's first recording.
    use : str
        Which of their executions become templates: ``first`` (of each type),
        ``first:K``, ``all``.
    weights : str
        ``consistency``, ``movement`` or ``uniform`` (`wooedtw.live.own`).
    mirror : tuple of str
        Actions also met done with the other limb.
    """

    templates: tuple[str, ...] = ()
    use: str = "first"
    weights: str = "consistency"
    mirror: tuple[str, ...] = ()

    def check(self) -> None:
        if self.weights not in WEIGHT_RULES:
            raise ValueError(f"protocol.weights: one of {', '.join(WEIGHT_RULES)}, got "
                             f"{self.weights!r}")


def load_recordings(folder) -> tuple[dict[str, Dataset], dict[str, PhysioSession]]:
    """What `wooedtw.data.annotated_takes.write_annotated` wrote: executions per label and the
    sessions by recording id."""
    folder = Path(folder)
    datasets = execution_sets([folder])
    sessions = {}
    for sub in sorted(p for p in (folder / "sessions").glob("*") if p.is_dir()):
        s = load_session(sub)
        sessions[sub.name] = PhysioSession(s.subject, sub.name, s)
    if not sessions:
        raise ValueError(f"{folder}: no sessions/<recording> folders")
    return datasets, sessions


def _executions_of(datasets: Mapping[str, Dataset], recordings: Sequence[str]):
    """The data sets restricted to the executions cut from `recordings`."""
    keep = set(recordings)
    out = {}
    for a, ds in datasets.items():
        sub = ds.subset(r.id for r in ds if r.id.rsplit("_", 1)[0] in keep)
        if len(sub):
            out[a] = sub
    return out


def _run(monitor, name: str, ps: PhysioSession) -> SessionResult:
    """A session through the monitor, named by its recording (the timeline's rows)."""
    return replace(run_session(monitor, ps, name), exercise=name)


def figures_of(results: Sequence[SessionResult], protocol: str, templates_from: str
               ) -> tuple[dict, pd.DataFrame]:
    """The study's figures over sessions, and one row per action."""
    rows = []
    n_found = n_right = n_true = n_events = n_false = 0
    per_action: dict[str, list[int]] = {}
    for r in results:
        m, unmatched = match(r)
        truth = r.truth
        n_true += len(truth)
        n_events += len(r.events)
        n_false += len(unmatched)
        n_found += len(m)
        right = m[m.detected_action == m.exercise] if len(m) else m
        n_right += len(right)
        for a, g in truth.groupby("action"):
            got = per_action.setdefault(a, [0, 0, 0])
            got[0] += len(g)
            if len(m):
                mine = m[m.exercise == a]
                got[1] += len(mine)
                got[2] += int((mine.detected_action == a).sum())
    for a, (t, f, ok) in sorted(per_action.items()):
        rows.append({"protocol": protocol, "templates_from": templates_from, "action": a,
                     "executions": t, "found": f, "found_pct": 100 * f / t if t else np.nan,
                     "right_action": ok, "right_action_pct": 100 * ok / t if t else np.nan})
    fig = {"protocol": protocol, "templates_from": templates_from,
           "sessions": len(results), "executions": n_true, "detections": n_events,
           "found": n_found, "found_pct": 100 * n_found / n_true if n_true else np.nan,
           "right_action_pct": 100 * n_right / n_true if n_true else np.nan,
           "false_alarms": n_false,
           "false_alarms_per_session": n_false / len(results) if results else np.nan,
           "f1": 2 * n_found / (n_true + n_events) if n_true + n_events else np.nan,
           "worst_action_found_pct": min((r["found_pct"] for r in rows), default=np.nan),
           "us_per_frame_median": float(np.median([r.us_per_frame for r in results]))
           if results else np.nan}
    # MTMM-DTW's figures as the physiotherapy study gives them (the shared ones agree)
    fig |= {k: v for k, v in study_figures(results).items() if k not in fig}
    return fig, pd.DataFrame(rows)


#: the leave-one-out protocols: every other action's templates, or those of the actions
#: moving the same body part (`run_study`'s `body_parts`)
LEAVE_ONE_OUT = "leave one exercise out"
SAME_PART = "leave one exercise out, same body part"
_UNKNOWN_COLUMNS = ["protocol", "templates_from", "left_out", *LEFT_OUT_COLUMNS]
_MOVEMENT_COLUMNS = ["protocol", "templates_from", "movement", "sessions", "minutes",
                     "false_alarms", "false_alarms_per_session", "false_alarms_per_min",
                     "fired"]


def run_study(folder, out, protocol: Protocol | None = None,
              monitor: MonitorConfig | None = None,
              progress: Callable[[str], None] | None = None,
              body_parts: Mapping[str, str] | None = None,
              segments: pd.DataFrame | None = None) -> dict[str, pd.DataFrame]:
    """The protocols of the module docstring on ingested recordings (`load_recordings`).

    Parameters
    ----------
    folder : path
        What `wooedtw.data.annotated_takes.write_annotated` wrote.
    out : path
        Where the tables go: summary (one row per protocol and template recording, the
        physiotherapy study's figures among them), actions (per action), sessions,
        events (every detection with its match, the labelled movement it lies in and,
        in the leave-one-out runs, the action left out),
        unknown (leave one exercise out per action left out, and pooled as ``all``),
        unknown_movements (false alarms on labelled movements no template is of), and
        the timeline figure of the first run's sessions.
    protocol : Protocol, optional
    monitor : MonitorConfig, optional
        The settings of every monitor of the study (default: the monitor's defaults).
    progress : callable, optional
        Hears a line per run.
    body_parts : mapping of str to str, optional
        The body part each action moves (labels with executions): leave one exercise
        out once more (`SAME_PART`) with the templates of the other actions moving the
        same part only, the confusable ones.
    segments : DataFrame, optional
        Labelled segments of the sessions (`wooedtw.study.open_set_figures.SEGMENT_COLUMNS`):
        false alarms lying in those of labels no template is of are counted apart
        (`wooedtw.study.open_set_figures.unknown_movements`).

    Returns
    -------
    dict of str to DataFrame
        The tables by name, as written.
    """
    protocol = protocol or Protocol()
    protocol.check()
    monitor = monitor or MonitorConfig()
    out = Path(out)
    datasets, sessions = load_recordings(folder)
    body_parts = {str(a): str(p) for a, p in dict(body_parts or {}).items()}
    stray = sorted(set(body_parts) - set(datasets))
    if stray:
        raise ValueError(f"recordings.body_parts.{stray[0]}: not a label with executions "
                         f"({', '.join(sorted(datasets))})")
    if segments is not None:
        segments = check_segments(segments, "segments")
    by_subject: dict[str, list[str]] = {}
    for rid, ps in sessions.items():
        by_subject.setdefault(ps.subject, []).append(rid)
    sources = list(protocol.templates) or [ids[0] for ids in by_subject.values()]
    unknown = [s for s in sources if s not in sessions]
    if unknown:
        raise ValueError(f"continuous.protocol.templates: {unknown[0]!r} is not a recording "
                         f"({', '.join(sessions)})")
    summary, actions, per_session, events, alarms, movements = [], [], [], [], [], []
    first_results = None

    def make(recordings, weights=None, only=None):
        sets = _executions_of(datasets, recordings)
        if only is not None:  # the others' executions enter no template, weight or scale
            sets = {a: ds for a, ds in sets.items() if a in only}
        return own_templates(sets, protocol.use, weights or protocol.weights,
                             [a for a in protocol.mirror if a in sets], warn=progress)

    def detections(name, src, r, unmatched, left_out=""):
        """The rows of events.csv: every detection of a run's session."""
        mine = segments[segments.recording == r.session] if segments is not None else None
        for i, e in enumerate(r.events):
            events.append({"protocol": name, "templates_from": src, "recording": r.session,
                           "action": e.action, "side": e.side, "first": e.first,
                           "last": e.last, "detected": e.detected, "reported": e.reported,
                           "complete": e.complete, "false_alarm": i in unmatched,
                           "movement": segment_of(e, mine) if mine is not None else "",
                           "left_out": left_out})

    def record(name, src, results, known):
        fig, table = figures_of(results, name, src)
        if segments is not None:
            moves = unknown_movements(results, segments, known)
            movements.append(moves.assign(protocol=name, templates_from=src))
            every = moves.iloc[-1]
            fig |= {"unknown_movement_min": every.minutes,
                    "unknown_movement_false_alarms": every.false_alarms,
                    "unknown_movement_false_alarms_per_session":
                        every.false_alarms_per_session,
                    "unknown_movement_false_alarms_per_min": every.false_alarms_per_min}
        summary.append(fig)
        actions.append(table)
        for r in results:
            m, unmatched = match(r)
            per_session.append({"protocol": name, "templates_from": src,
                                "recording": r.session, "executions": len(r.truth),
                                "detections": len(r.events), "found": len(m),
                                "false_alarms": len(unmatched)})
            detections(name, src, r, unmatched)
        if progress is not None:
            progress(f"{name} (templates from {src}): found {fig['found']} of "
                     f"{fig['executions']} ({fig['found_pct']:.1f} %), "
                     f"{fig['false_alarms']} false alarms in {fig['sessions']} sessions")
        return results

    def leave_out(name, src, tests, partners):
        """Each action's runs with the templates of `partners[action]` only, over the
        test sessions holding it; a row per action and the pooled one."""
        runs = []
        for left_out, keep in partners.items():
            holding = [rid for rid in tests
                       if left_out in sessions[rid].session.intervals().action.tolist()]
            if not keep or not holding:
                continue
            mon = Monitor(make([src], only=keep), monitor)
            res = [_run(mon, rid, sessions[rid]) for rid in holding]
            runs.append((left_out, keep, res))
            for r in res:
                detections(name, src, r, match(restricted(r, keep))[1], left_out)
            alarms.append({"protocol": name, "templates_from": src, "left_out": left_out,
                           **left_out_figures(res, left_out, keep)})
        if not runs:
            return
        pooled = pooled_figures(runs)
        alarms.append({"protocol": name, "templates_from": src, "left_out": "all",
                       **pooled_row(pooled)})
        # the figures of the executions of the actions kept, which have their templates
        fig, _ = figures_of([restricted(r, kept) for _, kept, res in runs for r in res],
                            name, src)
        fig |= {k: pooled[k] for k in ("false_alarms_per_execution", "left_out_executions",
                                       "left_out_detections",
                                       "left_out_detections_per_execution")}
        summary.append(fig)
        if progress is not None:
            progress(f"{name} (templates from {src}): {pooled['false_alarms']} false alarms, "
                     f"{pooled['false_alarms_per_execution']:.3f} per execution left out")

    for src in sources:
        subject = sessions[src].subject
        tests = [rid for rid in by_subject[subject] if rid != src]
        if not tests:
            continue
        templates = make([src])
        known = sorted({t.action for t in templates})
        mon = Monitor(templates, monitor)
        res = record("own templates", src, [_run(mon, rid, sessions[rid]) for rid in tests],
                     known)
        first_results = first_results or res
        uniform = make([src], "uniform")
        spring = SpringMonitor([replace(t, detector_weights=None) for t in uniform], monitor)
        record("own templates, SPRING only", src,
               [_run(spring, rid, sessions[rid]) for rid in tests], known)
        leave_out(LEAVE_ONE_OUT, src, tests,
                  {a: [b for b in known if b != a] for a in known})
        leave_out(SAME_PART, src, tests,
                  {a: [b for b in known if b != a and body_parts.get(b) == body_parts[a]]
                   for a in known if a in body_parts})
    if len(by_subject) > 1:  # population: the other subjects' template recordings
        for subject, ids in by_subject.items():
            others = [s for s in sources if sessions[s].subject != subject]
            if not others:
                continue
            templates = make(others)
            mon = Monitor(templates, monitor)
            record("population", "+".join(others),
                   [_run(mon, rid, sessions[rid]) for rid in ids],
                   {t.action for t in templates})
    if not summary:
        raise ValueError(f"{folder}: no subject has a recording besides its template "
                         "recording to test on")
    tables = {"summary": pd.DataFrame(summary), "actions": pd.concat(actions,
                                                                      ignore_index=True),
              "sessions": pd.DataFrame(per_session), "events": pd.DataFrame(events),
              "unknown": pd.DataFrame(alarms, columns=_UNKNOWN_COLUMNS),
              "unknown_movements": (pd.concat(movements, ignore_index=True)
                                    [_MOVEMENT_COLUMNS] if movements
                                    else pd.DataFrame(columns=_MOVEMENT_COLUMNS))}
    for name, table in tables.items():
        atomic_write_csv(out / f"{name}.csv", table)
    from . import plots  # matplotlib: loaded when a figure is drawn

    plots.detection_timeline(first_results, out / "figures" / "timeline.png",
                             out / "figures" / "timeline.csv")
    return tables


# --------------------------------------------------------------------------- the workflow's


def _signals_of(doc: Mapping | None, where: str) -> dict:
    out = {}
    for label, d in dict(doc or {}).items():
        try:
            out[str(label)] = SegmentSignal.from_dict(d)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}.{label}: {exc}") from None
    return out


def checked(cfg: Mapping) -> dict:
    """The ``recordings`` section built once (a bad value named by its key path): the
    reader, reading options, own options, annotation format, signals, repetition rule,
    protocol, body parts and monitor settings."""
    where = "recordings"
    r = reader(cfg.get("format", ""))
    if not cfg.get("path"):
        raise ValueError(f"{where}.path: the recordings (a file, folder or manifest)")
    if bool(cfg.get("annotations")) == bool(cfg.get("segments")):
        raise ValueError(f"{where}: give annotations (a table of executions) or segments (a "
                         "table of labelled segments, split into repetitions), one of them")
    if cfg.get("segments") and not cfg.get("repetition_signals"):
        raise ValueError(f"{where}.repetition_signals: segments are split by a signal per "
                         "label; name one")
    rule = RepetitionRule.from_dict(cfg.get("repetition_rule") or {},
                                    f"{where}.repetition_rule")
    p = dict(cfg.get("protocol") or {})
    protocol = Protocol(tuple(p.get("templates") or ()), str(p.get("use", "first")),
                        str(p.get("weights", "consistency")), tuple(p.get("mirror") or ()))
    protocol.check()
    parts = cfg.get("body_parts") or {}
    if not isinstance(parts, Mapping) or not all(isinstance(v, str) and v
                                                 for v in parts.values()):
        raise ValueError(f"{where}.body_parts: a body part (a name) per label, e.g. "
                         "{Squat: legs, JumpJack: arms}")
    return {"reader": r,
            "reading": ReadOptions.from_dict(cfg.get("reading"), f"{where}.reading"),
            "options": r.own_options(cfg.get("options"), f"{where}.options"),
            "annotation_format": AnnotationFormat.from_dict(cfg.get("annotation_format"),
                                                            f"{where}.annotation_format"),
            "signals": _signals_of(cfg.get("signals"), f"{where}.signals"),
            "repetition_signals": _signals_of(cfg.get("repetition_signals"),
                                              f"{where}.repetition_signals"),
            "repetition_rule": rule, "protocol": protocol,
            "body_parts": {str(k): v for k, v in parts.items()},
            "monitor": MonitorConfig.from_dict(cfg.get("monitor"), f"{where}.monitor")}


def repetitions_of_config(cfg: Mapping, out, progress=None, say=None,
                          segments_out=None) -> pd.DataFrame:
    """The repetitions inside the configured segment table, as an annotation table; with
    `segments_out`, every labelled segment there too, in the recordings' frames
    (`wooedtw.study.open_set_figures.SEGMENT_COLUMNS`: recording id, label, 0-based first and
    last frame), for `run_study`'s false alarms on movements without templates."""
    c = checked(cfg)
    takes = c["reader"].takes(cfg["path"], c["reading"], c["options"], progress)
    fmt = c["annotation_format"]
    table = read_table(cfg["segments"], fmt)
    aliases = {t.id: tuple({t.id, Path(t.source).name, Path(t.source).stem}) for t in takes}
    parts = split_by_recording(cfg["segments"], table, aliases)
    found, every = [], []
    for t in takes:
        if t.id in parts:
            n = annotations_of(cfg["segments"], parts[t.id], t.n_frames, t.frame_rate, fmt,
                               warn=say)
            segs = pd.DataFrame({"first": n.first, "last": n.last, "label": n.label})
            found.append(split_segments(t, segs, c["repetition_signals"],
                                        c["repetition_rule"], say))
            every.append(segs.assign(recording=t.id))
    reps = pd.concat(found, ignore_index=True)
    atomic_write_csv(out, reps)
    if segments_out is not None:
        atomic_write_csv(segments_out, pd.concat(every, ignore_index=True)
                         [list(SEGMENT_COLUMNS)])
    return reps


def ingest_of_config(cfg: Mapping, annotations, out, progress=None, say=None):
    """The configured recordings cut by `annotations` (the configured table, or the
    repetitions found in the segments: then 0-based frames, end exclusive, as
    `repetitions_of_config` writes them)."""
    c = checked(cfg)
    fmt = c["annotation_format"] if cfg.get("annotations") else AnnotationFormat()
    own = c["options"].as_dict() if c["options"] is not None else None
    datasets, sessions = read_annotated(c["reader"].name, cfg["path"], annotations,
                                        c["reading"], own, fmt, c["signals"],
                                        progress=progress, say=say)
    write_annotated(datasets, sessions, out)
    return datasets, sessions


def study_of_config(cfg: Mapping, folder, out, progress=None, segments=None
                    ) -> dict[str, pd.DataFrame]:
    """`run_study` with the configured protocol, body parts and monitor, and the labelled
    `segments` where given (a table as `repetitions_of_config` writes it); its headline
    too."""
    c = checked(cfg)
    seg = None
    if segments is not None:
        try:
            seg = pd.read_csv(segments, keep_default_na=False)
        except FileNotFoundError:
            raise ValueError(f"{segments}: missing (the segments of the recordings)") from None
        seg = check_segments(seg, str(segments))
    tables = run_study(folder, out, c["protocol"], c["monitor"], progress, c["body_parts"],
                       seg)
    # the physiotherapy study's names (`headline.continuous_headline`) where it has them
    cols = {"found_pct": "found %", "worst_action_found_pct": "worst action found %",
            "right_action_pct": "right action %", "false_alarms_per_session":
            "false alarms per session", "f1": "F1", "us_per_frame_median": "us per frame",
            "missed_pct": "missed %",
            "false_alarms_pct_idle_1s": "false alarms % of idle intervals >= 1 s",
            "false_alarms_pct_idle_1s_any": "same, any overlap",
            "false_alarms_per_idle_min": "false alarms per idle min",
            "exercise_accuracy_pct": "exercise %",
            "exercise_type_accuracy_pct": "exercise and type %",
            "count_error_per_session": "count error per session",
            "false_alarms_per_execution": "false alarms per execution left out",
            "unknown_movement_false_alarms_per_session":
                "false alarms on unknown movement per session"}
    cols = {k: v for k, v in cols.items() if k in tables["summary"].columns}
    head = tables["summary"][["protocol", "templates_from", *cols]].rename(columns=cols)
    tables["headline"] = head.round(3)
    atomic_write_csv(Path(out) / "headline.csv", tables["headline"])
    return tables
