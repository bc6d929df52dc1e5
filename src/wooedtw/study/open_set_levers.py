"""What each lever against movement no template is of gives on the physio-imu sessions.

The monitor's judgement of a repetition at its end changes what is counted, never what is
followed (`wooedtw.live.open_set`; `tests/test_open_set.py` checks it on generated
streams), so every rule can be measured on one run: the own-templates protocol and leave
one exercise out (`physio_sessions`, its onset factors by F1 per subject as the own part
chose them), every event kept with rejection off, then each rule below keeps or drops
each event, and the figures are MTMM-DTW's (`physio_sessions.figures`). The rule
``own spread, whole body`` at factor c is the monitor's own (`MonitorConfig.reject_factor`
c): its rows are what the monitor gives.

What enters a template's rule comes from the template sessions only (the subject's
executions in them); in leave one exercise out nothing of the left-out exercise does
(its executions are no negatives of the other templates).

Rules (a repetition is kept where its cost is at most the bound):

- **own spread, whole body**: whole-body cost (every channel weighted 1) against
  c times the yardstick of the template's action's own executions' whole-body costs
  (`open_set.yardstick`: the largest, times its step from the second largest);
- **own spread, template's weights**: the same with the template's joint weights;
- **own spread of its type**: whole-body, the own executions of the template's
  execution type only;
- **other templates (background)**: the template-weighted cost against m times the lowest
  such cost of the same frames under the other actions' templates the monitor holds;
- **negatives, template's weights** and **negatives, whole body**: the cost against m
  times the lowest cost of the other exercises' template-session executions against the
  template (those the monitor has templates of).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd

from ..data.readers.physio_imu import PhysioSession, is_annotated, read_sessions
from ..data.recording import Dataset, load
from ..dtw.alignment import align
from ..live.monitor import Monitor, MonitorConfig
from ..live.open_set import body_cost, own_rest, yardstick
from ..live.template import Template
from .physio_sessions import REJECTING, figures, own_templates, run_session

#: (lever, bound's name, parameters tried)
LEVERS = (
    ("own spread, whole body", "c", (2.0, 2.5, 3.0, 3.5, 4.0, 5.0)),
    ("own spread, template's weights", "c", (1.5, 2.0, 3.0, 4.0)),
    ("own spread of its type, whole body", "c", (2.0, 3.0, 4.0, 6.0)),
    ("other templates (background)", "m", (0.6, 0.8, 1.0)),
    ("negatives, template's weights", "m", (0.6, 0.8, 1.0)),
    ("negatives, whole body", "m", (0.6, 0.8, 1.0)),
)


def _weighted(frames: np.ndarray, t: Template) -> float:
    """The template-weighted DTW cost of frames against the template."""
    return align(frames, t.variants()[0][1], t.weights, open_end=False).normalized_cost


def _costs(frames: np.ndarray, t: Template) -> tuple[float, float]:
    """Template-weighted and whole-body (`open_set.body_cost`) cost against the template."""
    return _weighted(frames, t), body_cost(frames, t.variants()[0][1])


def features(templates: Mapping[str, Dataset], executions: Mapping[str, Dataset],
             sessions: Sequence[PhysioSession], factors: pd.DataFrame,
             config: MonitorConfig | None = None, progress=None):
    """Every event of both protocols with its costs, and every template's costs of the
    subject's template-session executions. `templates`: the annotated ones (one per type),
    `executions`: every template-session execution; `factors`: per subject the onset
    factor of each type (columns ``onset_factor_<type>``). Returns (events, calibration,
    results): results maps (subject, exercise, known) to the `SessionResult`."""
    cfg = replace(config or MonitorConfig(), reject_factor=0.0)
    events, calib, results = [], [], {}
    for s in sorted({ps.subject for ps in sessions}):
        row = factors[factors.subject == s].iloc[0]
        mine = [replace(t, onset_factor=float(row[f"onset_factor_{t.execution}"]))
                for t in own_templates(templates, s, executions=executions)]
        by_ref = {t.reference_id: t for t in mine}
        for t in mine:
            for a, ds in executions.items():
                for r in ds:
                    if r.subject == s and r.id != t.reference_id:
                        own = t.compared(own_rest(r.rotations, r.segments), r.rotations)
                        cw, cu = _costs(own, t)
                        calib.append({"ref": t.reference_id, "action": a,
                                      "execution": r.execution, "t_action": t.action,
                                      "t_execution": t.execution, "cw": cw, "cu": cu})
        for ps in (p for p in sessions if p.subject == s):
            frames = ps.session.stream()
            for known in (True, False):
                use = mine if known else [t for t in mine if t.action != ps.action]
                res = run_session(Monitor(use, cfg), ps)
                results[s, ps.action, known] = res
                for i, e in enumerate(res.events):
                    t = by_ref[e.reference_id]
                    x = frames[e.first:e.last + 1]
                    cw, cu = _costs(x, t)
                    other = min((_weighted(x, o) for o in use if o.action != t.action),
                                default=np.nan)
                    events.append({"subject": s, "exercise": ps.action, "known": known,
                                   "i": i, "ref": t.reference_id, "cw": cw, "cu": cu,
                                   "co": other})
        if progress is not None:
            progress(f"open-set levers: {s} done")
    return pd.DataFrame(events), pd.DataFrame(calib), results


def bounds(events: pd.DataFrame, calib: pd.DataFrame) -> pd.DataFrame:
    """Per event the quantities its rules compare with (from the calibration rows of its
    template; negatives without the session's exercise where it has no template)."""
    ev = events.copy()
    same = calib[calib.action == calib.t_action]
    typ = same[same.execution == same.t_execution]
    neg = calib[calib.action != calib.t_action]
    ev["u_own"] = ev.ref.map(same.groupby("ref").cu.apply(yardstick))
    ev["w_own"] = ev.ref.map(same.groupby("ref").cw.apply(yardstick))
    ev["u_type"] = ev.ref.map(typ.groupby("ref").cu.apply(yardstick))
    for col, c in (("w_neg", "cw"), ("u_neg", "cu")):
        keep = {(r, e): g[c].min() for (r, e), g in neg.groupby(["ref", "action"])}
        ev[col] = [min((v for (r, a), v in keep.items()
                        if r == ref and (known or a != ex)), default=np.nan)
                   for ref, ex, known in zip(ev.ref, ev.exercise, ev.known, strict=True)]
    return ev


def _kept(ev: pd.DataFrame, lever: str, p: float) -> np.ndarray:
    cost, bound = {
        "own spread, whole body": (ev.cu, ev.u_own),
        "own spread, template's weights": (ev.cw, ev.w_own),
        "own spread of its type, whole body": (ev.cu, ev.u_type),
        "other templates (background)": (ev.cw, ev.co),
        "negatives, template's weights": (ev.cw, ev.w_neg),
        "negatives, whole body": (ev.cu, ev.u_neg),
    }[lever]
    return ~(cost > p * bound).to_numpy()  # NaN bound (nothing to judge by): kept


def lever_table(events: pd.DataFrame, calib: pd.DataFrame, results: Mapping) -> pd.DataFrame:
    """One row per lever and parameter (and one without rejection): MTMM-DTW's figures of
    the own-templates protocol, and leave one exercise out in false detections per
    execution."""
    ev = bounds(events, calib)
    rows = []
    for lever, name, grid in (("none", "", (np.nan,)), *LEVERS):
        for p in grid:
            keep = np.ones(len(ev), bool) if lever == "none" else _kept(ev, lever, p)
            figs = {}
            for known in (True, False):
                out = []
                for (s, ex, kn), res in sorted(results.items()):
                    if kn != known:
                        continue
                    mine = (ev.subject == s) & (ev.exercise == ex) & (ev.known == kn)
                    ok = set(ev.i[mine & keep])
                    out.append(replace(res, events=[e for i, e in enumerate(res.events)
                                                    if i in ok]))
                figs[known] = figures(out, known)
            a, b = figs[True], figs[False]
            rows.append({"lever": lever, "bound": name, "parameter": p,
                         "missed_pct": a["missed_pct"],
                         "false_alarms_pct_idle_1s": a["false_alarms_pct_idle_1s"],
                         "false_alarms_pct_idle_1s_any": a["false_alarms_pct_idle_1s_any"],
                         "exercise_accuracy_pct": a["exercise_accuracy_pct"],
                         "exercise_type_accuracy_pct": a["exercise_type_accuracy_pct"],
                         "f1": a["f1"],
                         "leave_one_out_per_execution": b["false_alarms_per_execution"],
                         "leave_one_out_false_alarms": b["false_alarms"]})
    return pd.DataFrame(rows)


def run_files(files, factors_csv, monitor_settings: Mapping | None = None,
              progress=None) -> pd.DataFrame:
    """`lever_table` on the actions' files (`layout.ActionFiles` with `templates` and
    `sessions`), the onset factors of the own part's ``factors.csv`` (own templates, by
    F1) and the monitor settings of ``continuous.monitor``."""
    cfg = MonitorConfig.from_dict(dict(monitor_settings or {}), "continuous.monitor")
    full = {a: load(f.templates) for a, f in files.items()}
    annotated = {a: tm.subset([r.id for r in tm if is_annotated(r)])
                 for a, tm in full.items()}
    sessions = [ps for a, f in files.items() for ps in read_sessions(f.sessions, a)]
    factors = pd.read_csv(factors_csv)
    factors = factors[(factors.protocol == "own templates")
                      & (factors.design == "detect and follow")]
    if factors.empty:
        raise ValueError(f"{factors_csv}: no onset factors of own templates (detect and "
                         f"follow); the levers take those, not {REJECTING!r}'s")
    events, calib, results = features(annotated, full, sessions, factors, cfg, progress)
    return lever_table(events, calib, results)
