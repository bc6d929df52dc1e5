"""Real continuous sessions with annotated executions: the monitor against MTMM-DTW's
protocols and figures (the physiotherapy data set, `wooedtw.data.readers.physio_imu`).

Protocols, each over every subject's test sessions (one exercise per session, executions
back to back within a block of one type, idle between blocks):

- **own templates** (MTMM-DTW's, 2014): per subject, one template per
  exercise and execution type from that subject's own template session (24 templates),
  all loaded at once, run over that subject's test sessions;
- **population**: templates and weights from the other subjects only (per exercise and
  type the medoid of their executions; the joint weights of the per-action study's fold
  in which the subject is the test subject); the onset factors are chosen on the other
  subjects each with templates from the three that are neither they nor the test subject;
- **leave one exercise out**: own templates without those of the session's exercise,
  so everything detected is a false alarm;
- **own templates (whole template session)**, and leave one exercise out with them: as
  own templates, with every execution of the template session (three per type, the two
  not annotated found from the annotated one, `wooedtw.data.other_executions`) a template.

Figures as MTMM-DTW defines them: missed executions (share of true executions with no
detection matching it at IoU >= 0.5), false alarms (share of idle intervals in which an
unmatched detection lies, and unmatched detections per idle minute), exercise
classification (matched detections of the right exercise) and exercise plus execution
type; ours: detection F1, repetition count error per session, onset and end delays, time
per frame.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import atomic_write_csv
from ..data.readers.physio_imu import PhysioSession, is_annotated, read_sessions
from ..data.recording import Dataset, load
from ..fitting.live_metrics import interval_iou, one_to_one
from ..fitting.onsets import choose_factors
from ..live.detector import detector_weights
from ..live.monitor import Monitor, MonitorConfig, SpringMonitor
from ..live.open_set import own_costs
from ..live.spread import sibling_ratios, spreads, with_spread
from ..live.template import Template, make_template
from . import headline
from .layout import read_folds
from .scoring import choose_reference, pairwise_costs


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
    session: str = ""  # which session: its recording id, or subject_exercise


def run_session(monitor, ps: PhysioSession, key: str = "") -> SessionResult:
    """Feed a session through a (reset) monitor, ending with the repetition in progress;
    the result says which session by `key` (default ``<subject>_<exercise>``)."""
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
                         ps.session.idle_intervals(), ps.session.frame_rate, us,
                         key or f"{ps.subject}_{ps.action}")


def match(res: SessionResult) -> tuple[pd.DataFrame, list[int]]:
    """One-to-one matches (IoU >= 0.5, best first) of events to true executions, and the
    indices of the unmatched events."""
    truth = res.truth
    pairs = one_to_one(res.events, truth)
    rows = []
    for iou, i, k in pairs:
        e, r = res.events[i], truth.iloc[k]
        rows.append({"subject": res.subject, "exercise": r.action,
                     "repetition": int(r.repetition), "execution": r.execution,
                     "detected_action": e.action,
                     "detected_execution": getattr(e, "execution", ""), "iou": iou,
                     "onset_delay_ms": (e.detected - r["first"]) / res.frame_rate * 1e3,
                     "end_delay_ms": (e.reported - r["last"]) / res.frame_rate * 1e3})
    matched = {i for _, i, _ in pairs}
    return pd.DataFrame(rows), [i for i in range(len(res.events)) if i not in matched]


def miss_reasons(results: Sequence[SessionResult]) -> pd.DataFrame:
    """Why each true execution without a match was missed, one row each: ``not detected``
    (no event overlaps it), ``merged`` (the event overlapping it most also covers most of
    a neighbouring execution), ``matched to a neighbour`` (that event is matched to
    another execution) or ``misplaced`` (overlaps, but with IoU below 0.5)."""
    rows = []
    for res in results:
        m, _ = match(res)
        done = set(m.repetition) if len(m) else set()
        truth = res.truth.reset_index(drop=True)
        for k, r in truth.iterrows():
            if int(r.repetition) in done:
                continue
            over = [(min(e.last, r["last"]) - max(e.first, r["first"]) + 1, e)
                    for e in res.events]
            over = [(o, e) for o, e in over if o > 0]
            if not over:
                reason = "not detected"
            else:
                _, e = max(over, key=lambda x: x[0])
                covers = [j for j, q in truth.iterrows() if j != k and
                          min(e.last, q["last"]) - max(e.first, q["first"]) + 1
                          > 0.5 * (q["last"] - q["first"] + 1)]
                if covers:
                    reason = "merged"
                elif any(interval_iou(e.first, e.last, q["first"], q["last"]) >= 0.5
                         for j, q in truth.iterrows() if j != k):
                    reason = "matched to a neighbour"
                else:
                    reason = "misplaced"
            rows.append({"subject": res.subject, "exercise": res.exercise,
                         "repetition": int(r.repetition), "execution": r.execution,
                         "reason": reason})
    return pd.DataFrame(rows, columns=["subject", "exercise", "repetition", "execution",
                                       "reason"])


#: idle intervals at least this long count in the ``_1s`` false-alarm figures
LONG_IDLE_S = 1.0


def figures(results: Sequence[SessionResult], known: bool = True) -> dict:
    """MTMM-DTW's figures and ours over sessions (`known` False: the sessions'
    exercise has no template, so every detection is a false alarm).

    False alarms per idle interval three ways: ``false_alarms_pct_idle_intervals`` every
    idle interval, hit where at least half of an unmatched detection lies in it (the
    figure before 0.6); ``false_alarms_pct_idle_1s`` only idle intervals of at least
    `LONG_IDLE_S` (a session's tail of a few frames is no interval a person rests in),
    same rule; ``false_alarms_pct_idle_1s_any`` those, hit by any overlap."""
    n_true = sum(len(r.truth) for r in results)
    n_events = sum(len(r.events) for r in results)
    matched, idle_hit, idle_n, false, idle_frames, count_err = [], 0, 0, 0, 0, []
    long_n, long_half, long_any = 0, 0, 0
    for r in results:
        m, unmatched = match(r) if known else (pd.DataFrame(), list(range(len(r.events))))
        matched.append(m)
        false += len(unmatched)
        idle_n += len(r.idle)
        idle_frames += sum(b - a + 1 for a, b in r.idle)
        for a, b in r.idle:
            inside = [min(r.events[i].last, b) - max(r.events[i].first, a) + 1
                      for i in unmatched]
            # an idle interval with an unmatched detection mostly in it
            half = any(o > 0.5 * (r.events[i].last - r.events[i].first + 1)
                       for o, i in zip(inside, unmatched, strict=True))
            idle_hit += half
            if (b - a + 1) / r.frame_rate >= LONG_IDLE_S:  # not a session's short tail
                long_n += 1
                long_half += half
                long_any += any(o > 0 for o in inside)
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
           "false_alarms_pct_idle_1s": 100 * long_half / long_n if long_n else np.nan,
           "false_alarms_pct_idle_1s_any": 100 * long_any / long_n if long_n else np.nan,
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
                  weights: Mapping[str, np.ndarray] | str | None = "movement",
                  executions: Mapping[str, Dataset] | None = None) -> list[Template]:
    """The subject's own templates: every exercise's template-session executions of that
    subject (one per execution type), with joint weights per exercise, or by how far each
    channel moves in the template (``"movement"``); each with the whole-body costs of
    the subject's other executions of its exercise in `executions` (default
    `templates`: the template sessions), by which the monitor rejects what is not that
    exercise (`wooedtw.live.open_set`)."""
    executions = templates if executions is None else executions
    out = []
    for action, tm in templates.items():
        k = len(tm.joint_names)
        mine = [r for r in executions[action] if r.subject == subject]
        for r in tm:
            if r.subject != subject:
                continue
            if isinstance(weights, str) or weights is None:
                t = make_template(tm, r.id, np.ones(k), [], action=action)
                if weights == "movement":
                    t = replace(t, weights=movement_weights(t))
            else:
                t = make_template(tm, r.id, weights[action], [], action=action)
            out.append(replace(t, own_costs=own_costs(t, mine)))
    return out


def population_templates(datasets: Mapping[str, Dataset], subject: str | Collection[str],
                         weights: Mapping[str, np.ndarray] | None = None,
                         costs: dict | None = None) -> list[Template]:
    """Templates from the subjects other than `subject` (one, or several): per exercise
    and execution type the medoid of their executions (offline DTW,
    `study.scoring.choose_reference`), with the exercise's joint weights (uniform unless
    given); each template's cost scale from those executions. `costs`, a dict kept
    between calls, holds each exercise and type's DTW costs between all its executions,
    computed once: the medoid of any subset is read from it (the same medoid)."""
    skip = {subject} if isinstance(subject, str) else set(subject)
    out = []
    for action, ds in datasets.items():
        k = len(ds.joint_names)
        w = np.ones(k) if weights is None else weights[action]
        others = [r for r in ds if r.subject not in skip]
        for kind in sorted({r.execution for r in others}):
            ids = [r.id for r in others if r.execution == kind]
            cost = None
            if costs is not None:
                if (action, kind) not in costs:
                    every = [r.id for r in ds if r.execution == kind]
                    costs[action, kind] = ({x: i for i, x in enumerate(every)},
                                           pairwise_costs(ds, every))
                where, full = costs[action, kind]
                pos = [where[x] for x in ids]
                cost = full[np.ix_(pos, pos)]
            ref, _ = choose_reference(ds, ids, cost=cost)
            out.append(make_template(ds, ref, w, ids[::3], action=action))
    return out


def factor_keys(templates: Sequence[Template]) -> list[str]:
    """The groups that share an onset factor: one per execution type ("" if none)."""
    return sorted({t.execution for t in templates})


def with_factors(templates: Sequence[Template], factors: Mapping[str, float]) -> list[Template]:
    """The templates with the onset factor of their execution type."""
    return [replace(t, onset_factor=factors[t.execution]) for t in templates]


#: onset factors tried per execution type, and for plain SPRING (one for all)
ONSET_GRID = (0.3, 0.4, 0.5, 0.6)
SPRING_GRID = (0.1, 0.2, 0.3, 0.4)


def loso(sessions: Sequence[PhysioSession],
         templates_of: Callable[[str, str], list[Template]], grid: Sequence[float],
         config: MonitorConfig | None = None, design: type = Monitor,
         progress: Callable[[str], None] | None = None, known: bool = True,
         one_factor: bool = False, train_templates_of=None, memo: dict | None = None,
         unknown_alarms: float = 0.0, spread: Mapping[str, float] | None = None,
         exponents: Sequence[float] = ()) -> tuple[dict, list[SessionResult], dict]:
    """A protocol with its onset factors chosen leave-one-subject-out: for each subject,
    on the other subjects' sessions (each with `train_templates_of(subject, s)`, default
    their own `templates_of`), then that subject's sessions run with `templates_of`.

    The factors with the best detection F1 on the training sessions win (then the fewest
    false alarms); with `unknown_alarms` w > 0, the F1 less w times the detections per
    execution of the training sessions run without their own exercise's templates
    (`templates_of(s, exercise)`, the leave-one-exercise-out protocol, where every
    detection is a false alarm): factors that fire on movements no template is of lose.

    With `exponents`, each template's factor is its type's times its `spread` (by
    reference id, `wooedtw.live.spread.spreads`) to the power of one of them, chosen on
    the training sessions too, after the types' factors (``exponent`` in the factors).

    Where a training subject's templates do not depend on who is held out (the default
    `train_templates_of`), a subject's sessions run once per set of factors and are reused
    by every fold that trains on them, and by later calls given the same `memo` dict."""
    subjects = sorted({ps.subject for ps in sessions})
    results, chosen = [], {}
    shared = train_templates_of is None
    memo = {} if memo is None or not shared else memo
    train_templates_of = train_templates_of or (lambda held, s: templates_of(s, ""))

    def monitor(templates, f):  # the design with each template's onset factor from f
        factors = [f["" if one_factor else t.execution] for t in templates]
        scale = [spread[t.reference_id] if spread else 1.0 for t in templates]
        return design(with_spread(templates, factors, scale, f.get("exponent", 0.0)),
                      config or MonitorConfig())

    for s in subjects:
        train = [ps for ps in sessions if ps.subject != s]
        base = {x: train_templates_of(s, x) for x in {ps.subject for ps in train}}
        keys = [""] if one_factor else factor_keys(next(iter(base.values())))
        names = [*keys, "exponent"] if exponents else keys

        def key(factors, base=base, train=train, keys=names, held=s):
            f = dict(zip(keys, factors, strict=True))
            got = []
            for x in sorted(base):
                tag = (x, design.__name__, tuple(keys), factors, "" if shared else held)
                if tag not in memo:
                    mon = monitor(base[x], f)
                    memo[tag] = [run_session(mon, ps) for ps in train if ps.subject == x]
                got += memo[tag]
            fig = figures(got)
            if not unknown_alarms:
                return round(fig["f1"], 9), -fig["false_alarms"]
            alarms = 0
            for x in sorted(base):
                tag = (x, design.__name__, tuple(keys), factors, "unknown")
                if tag not in memo:
                    memo[tag] = []
                    for ps in train:
                        others = templates_of(x, ps.session.actions[0]) if (
                            ps.subject == x) else []
                        if others:  # (none: the subject's only exercise)
                            memo[tag].append(run_session(monitor(others, f), ps))
                alarms += sum(len(r.events) for r in memo[tag])
            return (round(fig["f1"] - unknown_alarms * alarms / fig["executions"], 9),
                    -fig["false_alarms"] - alarms)

        start = 0.5 if 0.5 in grid else grid[0]
        if exponents:  # the types' factors at the first exponent, then the exponent
            factors, _ = choose_factors(
                len(keys), grid, start,
                lambda c, score=key: score((*c, float(exponents[0]))),
                per_template=not one_factor)
            best = max((float(a) for a in exponents),
                       key=lambda a, c=factors, score=key: (score((*c, a)),
                                                            a == exponents[0]))
            factors = (*factors, best)
        else:
            factors, _ = choose_factors(len(keys), grid, start, key,
                                        per_template=not one_factor)
        f = dict(zip(names, factors, strict=True))
        chosen[s] = f
        mine = [ps for ps in sessions if ps.subject == s]
        cache = {}
        for ps in mine:
            k = ps.session.actions[0] if not known else ""
            if k not in cache:
                cache[k] = monitor(templates_of(s, k), f)
            results.append(run_session(cache[k], ps))
        if progress is not None:
            progress(f"{design.__name__} {s}: onset factors {f}, "
                     f"{sum(len(r.events) for r in results[-len(mine):])} events")
    return figures(results, known), results, chosen


def session_table(results: Sequence[SessionResult], protocol: str) -> pd.DataFrame:
    """One row per session: its figures."""
    rows = []
    for r in results:
        f = figures([r])
        rows.append({"protocol": protocol, "subject": r.subject, "exercise": r.exercise,
                     **{k: f[k] for k in ("executions", "detections", "matched", "missed_pct",
                                          "false_alarms", "exercise_accuracy_pct",
                                          "exercise_type_accuracy_pct", "f1",
                                          "us_per_frame_median")}})
    return pd.DataFrame(rows)


#: the design of the own part whose monitor rejects movement no template is of
#: (`MonitorConfig.reject_factor`, `wooedtw.live.open_set`)
REJECTING = "detect and follow, rejecting movement no template is of"

#: the parts of the study that run as separate jobs (`run_part`), in table order
PARTS = ("own", "session", "population", "spring")
_TABLES = ("summary", "sessions", "matches", "factors")


def run_part(files, part: str, monitor_settings: Mapping | None = None,
             grid: Sequence[float] = ONSET_GRID, spring_grid: Sequence[float] = SPRING_GRID,
             variant: str = "plain", progress=None, unknown_alarms: float = 0.0,
             timeline: Path | None = None, spread_exponents: Sequence[float] = ()
             ) -> dict[str, pd.DataFrame]:
    """One part of `run_files` (`PARTS`): ``own`` the own-templates and
    leave-one-exercise-out protocols (at both operating points with `unknown_alarms`;
    they share their training runs), ``session`` the same with every template the
    template sessions hold (the annotated one and those found from it: several per type;
    named ``(whole template session)``), ``population``, ``spring`` MTMM-DTW's method
    (the other parts take the annotated templates only; with `spread_exponents`, the
    session part's factors per template by their spread, `wooedtw.live.spread`, its
    exponent chosen leave one subject out among these). Its
    summary, sessions, matches and factors tables; ``own`` also draws the timeline figure
    into `timeline` (a folder) where given. The parts are independent, so a workflow
    runs them side by side and `combine` gives the tables of one `run_files`."""
    if part not in PARTS:
        raise ValueError(f"part: one of {', '.join(PARTS)}, got {part!r}")
    cfg = MonitorConfig.from_dict(dict(monitor_settings or {}), "continuous.monitor")
    templates = {a: load(f.templates) for a, f in files.items()}
    sessions = [ps for a, f in files.items() for ps in read_sessions(f.sessions, a)]
    rows, tables, matches, factors = [], [], [], []

    def record(name, design, fig, res, chosen, known=True):
        rows.append({"protocol": name, "design": design, **fig})
        tables.append(session_table(res, name).assign(design=design))
        if known:
            for r in res:
                m, _ = match(r)
                matches.append(m.assign(protocol=name, design=design))
        for s, f in chosen.items():
            factors.append({"protocol": name, "design": design, "subject": s,
                            **{"spread_exponent" if k == "exponent" else
                               f"onset_factor_{k or 'all'}": v for k, v in f.items()}})
        if progress is not None:
            progress(f"{name} ({design}): F1 {fig['f1']:.3f}, missed {fig['missed_pct']:.1f} %,"
                     f" false alarms {fig['false_alarms_pct_idle_intervals']:.1f} % of idle "
                     "intervals")

    if part == "session" and not has_found(templates):
        raise ValueError("part session: the templates hold no executions found in the "
                         "template sessions (the actions' found_templates is 0)")
    sessions_held = templates  # every template-session execution: the own costs' source
    if part != "session":  # MTMM-DTW's: the one annotated execution per type
        templates = {a: tm.subset([r.id for r in tm if is_annotated(r)])
                     for a, tm in templates.items()}
    if part in ("own", "session"):
        suffix = "" if part == "own" else " (whole template session)"

        def own(subject, exercise):
            t = own_templates(templates, subject, executions=sessions_held)
            return [x for x in t if x.action != exercise] if exercise else t

        spread, exponents = None, ()
        if part == "session" and spread_exponents:
            spread, exponents = {}, tuple(float(a) for a in spread_exponents)
            for s in sorted({ps.subject for ps in sessions}):
                mine = own(s, "")
                spread |= dict(zip((t.reference_id for t in mine), spreads(
                    mine, sibling_ratios(mine, cfg.onset)), strict=True))
        # the anchor's comparison without rejection (every repetition followed counts),
        # then, in the own part, the monitor as configured, rejecting what no template is of
        plain = replace(cfg, reject_factor=0.0)
        designs = [(weight, plain, "detect and follow" + (
            ", factors also by unknown-exercise alarms" if weight else ""))
            for weight in ((0.0, unknown_alarms) if unknown_alarms else (0.0,))]
        if part == "own" and cfg.reject_factor > 0:
            designs.append((0.0, cfg, REJECTING))
        memos: dict = {}  # the training runs of own templates, shared by the protocols
        own_results = None
        for weight, mcfg, design in designs:
            memo = memos.setdefault(mcfg.reject_factor, {})
            fig, res, chosen = loso(sessions, own, grid, mcfg, progress=progress, memo=memo,
                                    unknown_alarms=weight, spread=spread, exponents=exponents)
            record("own templates" + suffix, design, fig, res, chosen)
            if own_results is None:  # the timeline shows the factors by F1
                own_results = res
            fig, res, _ = loso(sessions, own, grid, mcfg, known=False, progress=progress,
                               memo=memo, unknown_alarms=weight, spread=spread,
                               exponents=exponents)
            record("leave one exercise out" + suffix, design, fig, res, chosen, known=False)
        if timeline is not None and part == "own":
            from . import plots as fig_mod  # matplotlib: loaded when a figure is drawn

            first = own_results[0].subject
            fig_mod.detection_timeline([r for r in own_results if r.subject == first],
                                       Path(timeline) / "timeline.png",
                                       Path(timeline) / "timeline.csv")
    elif part == "population":
        datasets = {a: load(f.dataset) for a, f in files.items()}
        folds = {a: read_folds(f.folds, datasets[a]) for a, f in files.items()}
        fold_of = {a: dict(zip(t.subject, t.fold, strict=False)) for a, t in folds.items()}

        def population_weights(subject):
            return {a: files[a].fold_weights(int(fold_of[a][subject]), variant).values
                    for a in files}

        costs: dict = {}  # DTW costs between executions, for every medoid of a subset

        def population(held, without=()):
            """Templates and weights from every subject but `held` and `without`: the test
            subject's, and for training subject s in that fold, from the three others."""
            return population_templates(datasets, {held, *without},
                                        population_weights(held), costs)

        fig, res, chosen = loso(sessions, lambda s, e: population(s), grid,
                                replace(cfg, reject_factor=0.0),
                                progress=progress,
                                train_templates_of=lambda held, s: population(held, (s,)))
        record("population", "detect and follow", fig, res, chosen)
    else:
        uniform = {a: np.ones(len(ds.joint_names)) for a, ds in templates.items()}
        fig, res, chosen = loso(sessions, lambda s, e: own_templates(templates, s, uniform),
                                spring_grid, replace(cfg, reject_factor=0.0), SpringMonitor,
                                progress, one_factor=True)
        record("own templates", "SPRING only (the anchor's method)", fig, res, chosen)
    return {"summary": pd.DataFrame(rows),
            "sessions": pd.concat(tables, ignore_index=True),
            "matches": pd.concat(matches, ignore_index=True) if matches else pd.DataFrame(),
            "factors": pd.DataFrame(factors)}


def has_found(templates: Mapping[str, Dataset]) -> bool:
    """Whether the templates hold executions found in the template sessions (beside the
    annotated ones): what the ``session`` part needs."""
    return any(not is_annotated(r) for tm in templates.values() for r in tm)


def write_part(tables: Mapping[str, pd.DataFrame], folder) -> None:
    """A part's tables as CSV files in `folder` (read back by `combine`)."""
    for name in _TABLES:
        atomic_write_csv(Path(folder) / f"{name}.csv", tables[name])


def read_part(folder) -> dict[str, pd.DataFrame]:
    """A part's tables as `write_part` wrote them."""
    out = {}
    for name in _TABLES:
        path = Path(folder) / f"{name}.csv"
        try:
            out[name] = pd.read_csv(path)
        except pd.errors.EmptyDataError:  # a part without rows of that table
            out[name] = pd.DataFrame()
        except FileNotFoundError:
            raise ValueError(f"{path}: missing (run the part first)") from None
    return out


def combine(parts: Sequence[Mapping[str, pd.DataFrame]], out) -> dict[str, pd.DataFrame]:
    """The study's tables from its parts (in `PARTS` order): summary, sessions, matches,
    factors and the headline, written into `out`."""
    tables_out = {name: pd.concat([p[name] for p in parts if len(p[name])],
                                  ignore_index=True) for name in _TABLES}
    tables_out["headline"] = headline.continuous_headline(tables_out["summary"])
    for name, table in tables_out.items():
        atomic_write_csv(Path(out) / f"{name}.csv", table)
    return tables_out


def run_files(files, out, monitor_settings: Mapping | None = None,
              grid: Sequence[float] = ONSET_GRID, spring_grid: Sequence[float] = SPRING_GRID,
              variant: str = "plain", progress=None, unknown_alarms: float = 0.0,
              spread_exponents: Sequence[float] = ()) -> dict[str, pd.DataFrame]:
    """The protocols of the module docstring on the actions' files (`layout.ActionFiles`
    with `templates` and `sessions`): tables into `out` (summary: one row per protocol
    and design; sessions; matches; factors: the onset factors chosen per test subject;
    headline) and the timeline figure of one subject's sessions. With `unknown_alarms` >
    0, the own-templates and leave-one-exercise-out protocols once more, their onset
    factors chosen with that weight of the training subjects' leave-one-exercise-out
    detections (`loso`): a second operating point, fewer false alarms for more misses.
    Every `PARTS` in turn (a workflow runs them as jobs side by side, `combine`), the
    ``session`` part where the templates hold executions found in the template sessions
    (`has_found`)."""
    out = Path(out)
    found = has_found({a: load(f.templates) for a, f in files.items()})
    parts = [run_part(files, part, monitor_settings, grid, spring_grid, variant, progress,
                      unknown_alarms, out / "figures" if part == "own" else None,
                      spread_exponents)
             for part in PARTS if part != "session" or found]
    return combine(parts, out)
