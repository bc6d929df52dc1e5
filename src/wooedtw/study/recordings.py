"""The continuous study on anyone's own recordings: any format, any annotation table.

The recordings come in by `wooedtw.data.annotated_takes` (executions per label, sessions with
frame truth; ``wooedtw ingest --annotations`` or the workflow's ``continuous.source``).
Templates come from named recordings (`Protocol.templates`), as a user makes them with
``wooedtw templates-from`` (`wooedtw.live.own`), and every other session of the same
subject is followed by the monitor with its defaults:

- **own templates**: per template recording, the templates of its executions
  (`Protocol.use`, `weights`, `mirror`), run on the same subject's other sessions;
- **leave one exercise out**: the same without one action's templates, over the sessions
  that hold that action: every detection overlapping one of its executions is a false
  alarm (a movement no template is of);
- **population** (where there are several subjects): the templates of the other subjects'
  template recordings;
- **SPRING only**: the same templates with uniform weights in a plain multi-template
  SPRING (`SpringMonitor`), its threshold the monitor's default.

Figures per protocol and per action: repetitions found (true executions matched one to
one by a detection of IoU >= 0.5, of any action) and of the right action, detections,
false alarms (detections matching no execution) per session, F1, time per frame.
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
    return fig, pd.DataFrame(rows)


def _unknown_alarms(results: Sequence[SessionResult], left_out: str) -> tuple[int, int]:
    """Detections overlapping executions of the action left out, and those executions."""
    hits, n = 0, 0
    for r in results:
        mine = r.truth[r.truth.action == left_out]
        n += len(mine)
        for e in r.events:
            if any(min(e.last, x.last) >= max(e.first, x.first) for x in mine.itertuples()):
                hits += 1
    return hits, n


def run_study(folder, out, protocol: Protocol | None = None,
              monitor: MonitorConfig | None = None,
              progress: Callable[[str], None] | None = None) -> dict[str, pd.DataFrame]:
    """The protocols of the module docstring on ingested recordings (`load_recordings`):
    tables into `out` (summary: one row per protocol and template recording; actions:
    per action; sessions; events: every detection with its match; unknown: leave one
    exercise out) and the timeline figure of the first run's sessions."""
    protocol = protocol or Protocol()
    protocol.check()
    monitor = monitor or MonitorConfig()
    out = Path(out)
    datasets, sessions = load_recordings(folder)
    by_subject: dict[str, list[str]] = {}
    for rid, ps in sessions.items():
        by_subject.setdefault(ps.subject, []).append(rid)
    sources = list(protocol.templates) or [ids[0] for ids in by_subject.values()]
    unknown = [s for s in sources if s not in sessions]
    if unknown:
        raise ValueError(f"continuous.protocol.templates: {unknown[0]!r} is not a recording "
                         f"({', '.join(sessions)})")
    summary, actions, per_session, events, alarms = [], [], [], [], []
    first_results = None

    def make(recordings, weights=None):
        sets = _executions_of(datasets, recordings)
        return own_templates(sets, protocol.use, weights or protocol.weights,
                             [a for a in protocol.mirror if a in sets], warn=progress)

    def record(name, src, results):
        fig, table = figures_of(results, name, src)
        summary.append(fig)
        actions.append(table)
        for r in results:
            m, unmatched = match(r)
            per_session.append({"protocol": name, "templates_from": src,
                                "recording": r.session, "executions": len(r.truth),
                                "detections": len(r.events), "found": len(m),
                                "false_alarms": len(unmatched)})
            matched = {}
            for row in m.itertuples():
                matched[row.repetition] = row
            for i, e in enumerate(r.events):
                events.append({"protocol": name, "templates_from": src,
                               "recording": r.session, "action": e.action, "side": e.side,
                               "first": e.first, "last": e.last, "detected": e.detected,
                               "reported": e.reported, "complete": e.complete,
                               "false_alarm": i in unmatched})
        if progress is not None:
            progress(f"{name} (templates from {src}): found {fig['found']} of "
                     f"{fig['executions']} ({fig['found_pct']:.1f} %), "
                     f"{fig['false_alarms']} false alarms in {fig['sessions']} sessions")
        return results

    for src in sources:
        subject = sessions[src].subject
        tests = [rid for rid in by_subject[subject] if rid != src]
        if not tests:
            continue
        templates = make([src])
        mon = Monitor(templates, monitor)
        res = record("own templates", src, [_run(mon, rid, sessions[rid]) for rid in tests])
        first_results = first_results or res
        uniform = make([src], "uniform")
        spring = SpringMonitor([replace(t, detector_weights=None) for t in uniform], monitor)
        record("own templates, SPRING only", src,
               [_run(spring, rid, sessions[rid]) for rid in tests])
        for left_out in sorted({t.action for t in templates}):
            rest = [t for t in templates if t.action != left_out]
            holding = [rid for rid in tests
                       if left_out in sessions[rid].session.intervals().action.tolist()]
            if not rest or not holding:
                continue
            mon = Monitor(rest, monitor)
            hits, n = _unknown_alarms([_run(mon, rid, sessions[rid]) for rid in holding],
                                      left_out)
            alarms.append({"templates_from": src, "left_out": left_out, "executions": n,
                           "detections": hits,
                           "detections_per_execution": hits / n if n else np.nan})
    if len(by_subject) > 1:  # population: the other subjects' template recordings
        for subject, ids in by_subject.items():
            others = [s for s in sources if sessions[s].subject != subject]
            if not others:
                continue
            mon = Monitor(make(others), monitor)
            record("population", "+".join(others),
                   [_run(mon, rid, sessions[rid]) for rid in ids])
    if not summary:
        raise ValueError(f"{folder}: no subject has a recording besides its template "
                         "recording to test on")
    tables = {"summary": pd.DataFrame(summary), "actions": pd.concat(actions,
                                                                      ignore_index=True),
              "sessions": pd.DataFrame(per_session), "events": pd.DataFrame(events),
              "unknown": pd.DataFrame(alarms, columns=["templates_from", "left_out",
                                                       "executions", "detections",
                                                       "detections_per_execution"])}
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
    protocol and monitor settings."""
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
    return {"reader": r,
            "reading": ReadOptions.from_dict(cfg.get("reading"), f"{where}.reading"),
            "options": r.own_options(cfg.get("options"), f"{where}.options"),
            "annotation_format": AnnotationFormat.from_dict(cfg.get("annotation_format"),
                                                            f"{where}.annotation_format"),
            "signals": _signals_of(cfg.get("signals"), f"{where}.signals"),
            "repetition_signals": _signals_of(cfg.get("repetition_signals"),
                                              f"{where}.repetition_signals"),
            "repetition_rule": rule, "protocol": protocol,
            "monitor": MonitorConfig.from_dict(cfg.get("monitor"), f"{where}.monitor")}


def repetitions_of_config(cfg: Mapping, out, progress=None, say=None) -> pd.DataFrame:
    """The repetitions inside the configured segment table, as an annotation table."""
    c = checked(cfg)
    takes = c["reader"].takes(cfg["path"], c["reading"], c["options"], progress)
    fmt = c["annotation_format"]
    table = read_table(cfg["segments"], fmt)
    aliases = {t.id: tuple({t.id, Path(t.source).name, Path(t.source).stem}) for t in takes}
    parts = split_by_recording(cfg["segments"], table, aliases)
    found = []
    for t in takes:
        if t.id in parts:
            n = annotations_of(cfg["segments"], parts[t.id], t.n_frames, t.frame_rate, fmt,
                               warn=say)
            segs = pd.DataFrame({"first": n.first, "last": n.last, "label": n.label})
            found.append(split_segments(t, segs, c["repetition_signals"],
                                        c["repetition_rule"], say))
    reps = pd.concat(found, ignore_index=True)
    atomic_write_csv(out, reps)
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


def study_of_config(cfg: Mapping, folder, out, progress=None) -> dict[str, pd.DataFrame]:
    """`run_study` with the configured protocol and monitor; its headline too."""
    c = checked(cfg)
    tables = run_study(folder, out, c["protocol"], c["monitor"], progress)
    cols = {"found_pct": "found %", "worst_action_found_pct": "worst action found %",
            "right_action_pct": "right action %", "false_alarms_per_session":
            "false alarms per session", "f1": "F1", "us_per_frame_median": "us per frame"}
    head = tables["summary"][["protocol", "templates_from", *cols]].rename(columns=cols)
    tables["headline"] = head.round(3)
    atomic_write_csv(Path(out) / "headline.csv", tables["headline"])
    return tables
