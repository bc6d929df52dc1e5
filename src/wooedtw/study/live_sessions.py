"""The live-sessions study: sessions of test subjects, monitors built from training
subjects only, every figure of `metrics` per subject, per fold and pooled.

Protocol, per test subject s:

- **templates**: for each action, the reference and CMA-ES weights of the study fold in
  which s was a test subject (the existing per-action rules), so no template saw s;
- **classifier**: fit on the repetitions of every subject that shares none of s's test
  folds;
- **onset factors**: each template's `onset_factor` is chosen from `grid` by the best pooled
  F1 on the sessions of those training subjects (at most `max_train` of them), fed to the
  same monitor, one template at a time (`choose_factors`);
- **session**: `make_session` of s, from s's own repetitions.

The fold of a subject, for the per-fold tables, is its fold in the first action.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import atomic_write_csv
from ..data.recording import Dataset, load
from ..data.sessions import SessionConfig, make_session
from ..fitting import live_metrics as metrics
from ..fitting.onsets import DEFAULT_GRID, choose_factors, spread, threshold_key
from ..live.assessor import fit_assessor
from ..live.classify import ActionClassifier
from ..live.monitor import Monitor, MonitorConfig, SpringMonitor
from ..live.open_set import own_costs
from ..live.template import Template, make_template
from . import headline
from . import open_set_figures as open_set
from .layout import PAPER_RECURSION, ActionFiles, read_folds
from .physio_sessions import SessionResult

#: onset factors tried for plain SPRING (one for all templates), on a complete match
SPRING_GRID = (0.2, 0.3, 0.4, 0.5, 0.6)


def check_mirror(mirror: Sequence[str], actions: Sequence[str]) -> None:
    """ValueError for a mirrored action that is not one of `actions` (a typo would
    otherwise leave the mirrored execution unrecognised without a word)."""
    unknown = [m for m in mirror if m not in actions]
    if unknown:
        raise ValueError(f"--mirror: {', '.join(map(repr, unknown))} is not one of the "
                         f"actions ({', '.join(actions)})")


def fold_template(files: ActionFiles, ds: Dataset, table: pd.DataFrame, fold: int,
                  mirror: bool = False, variant: str = "plw", path_weighting: bool | None = None,
                  turning: tuple[float, float] | None = None) -> tuple[Template, list[str]]:
    """The template of one study fold: its reference and the CMA-ES weights of `variant`
    (trained on the fold's training subjects), following with the recursion those weights
    were optimised for unless `path_weighting` says otherwise; with `turning` =
    ``(lag_s, gain)`` a follower on pose and turning with the fold's "turning-plain"
    weights. Returns the template and those training recordings; the template carries
    their whole-body costs (`wooedtw.live.open_set`: what the monitor rejects by)."""
    w = files.fold_weights(fold, variant, ds)
    train = table[table.fold != fold].recording.tolist()
    tw = None if turning is None else files.fold_weights(fold, "turning-plain").values
    t = make_template(ds, files.reference_id(fold, ds), w.values, train[::2], mirror=mirror,
                      path_weighting=w.path_weighting if path_weighting is None
                      else path_weighting, action=files.action, turning=turning,
                      turning_weights=tw)
    return replace(t, own_costs=own_costs(t, [ds[i] for i in train])), train


def study_templates(files: Mapping[str, ActionFiles], datasets: Mapping[str, Dataset],
                    folds: Mapping[str, pd.DataFrame], mirror: Sequence[str],
                    variant: str = "plw", path_weighting: bool | None = None,
                    turning: tuple[float, float] | None = None,
                    ) -> dict[tuple[str, int], Template]:
    """Every (action, fold) template of a finished study (`fold_template`)."""
    return {(action, int(fold)): fold_template(files[action], ds, folds[action], int(fold),
                                               action in mirror, variant, path_weighting,
                                               turning)[0]
            for action, ds in datasets.items() for fold in sorted(folds[action].fold.unique())}


def _subject_templates(subject, actions, folds, templates) -> list[Template]:
    """Each action's template from the fold in which `subject` was a test subject."""
    return [templates[a, int(folds[a][folds[a].subject == subject].fold.iloc[0])]
            for a in actions if subject in set(folds[a].subject)]


def _subject_classifier(subject, mine, datasets, folds) -> ActionClassifier | None:
    """The action classifier of subjects sharing none of `subject`'s test folds."""
    if len(mine) < 2:
        return None
    held = _held_out(subject, folds)
    return ActionClassifier.fit({t.action: [r.rotations for r in datasets[t.action]
                                            if r.subject not in held] for t in mine})


def _fold_of(subject: str, table: pd.DataFrame) -> int:
    return int(table[table.subject == subject].fold.iloc[0])


def _held_out(subject: str, folds: Mapping[str, pd.DataFrame]) -> set[str]:
    """Subjects sharing any test fold with `subject`."""
    held = set()
    for table in folds.values():
        for f in table[table.subject == subject].fold.unique():
            held |= set(table[table.fold == f].subject)
    return held


def session_study(datasets: Mapping[str, Dataset], folds: Mapping[str, pd.DataFrame],
                  templates: Mapping[tuple[str, int], Template],
                  session_cfg: SessionConfig | None = None,
                  monitor_cfg: MonitorConfig | None = None,
                  grid: Sequence[float] = DEFAULT_GRID,
                  progress: Callable[[str], None] | None = None,
                  design: type = Monitor, max_train: int = 10,
                  assessors: Mapping | None = None,
                  per_template: bool = True, leave_one_out: bool = False,
                  ) -> tuple[dict[str, pd.DataFrame], dict[str, Monitor]]:
    """Run the protocol of the module docstring (with `per_template` False, one
    `onset_factor` for all templates, as `choose_factors`); with `leave_one_out`, once
    more per action: each test subject holding it and another action followed by a
    monitor of the other actions only (their templates, classifier and onset factors
    chosen on training sessions of those actions: nothing of the one left out enters).

    Returns
    -------
    tables : dict of DataFrame
        ``subjects`` (one row per test subject: every figure, the monitor's and the
        ceiling's label agreement, us per frame, each template's chosen
        ``onset_factor_<action>``), ``matches`` (one row per matched repetition, with
        delays), ``folds`` (means per fold), ``summary`` (pooled and mean figures) and
        ``protocols`` (the physiotherapy study's figures,
        `wooedtw.study.open_set_figures.study_figures`: a row ``population``, its templates being
        the training subjects'; with `leave_one_out` one ``leave one movement out``,
        its false alarms per execution left out); with `leave_one_out` also
        ``unknown``, per action left out and pooled (`open_set.left_out_figures`).
    monitors : dict of subject -> Monitor
        Each test subject's monitor: its templates with the chosen onset factors, its
        classifier and assessors.
    """
    session_cfg = session_cfg or SessionConfig()
    monitor_cfg = monitor_cfg or MonitorConfig()
    actions = list(datasets)
    subjects = sorted({r.subject for ds in datasets.values() for r in ds})
    sessions = {}

    def session_of(s, wanted):
        """Subject s's session of the actions in `wanted` that s did."""
        have = tuple(a for a in wanted if s in set(folds[a].subject))
        if (s, have) not in sessions:
            sessions[s, have] = make_session({a: datasets[a] for a in have}, s, session_cfg)
        return sessions[s, have]

    def monitor_of(s, wanted):
        """Subject s's monitor of the actions in `wanted` (templates, classifier and
        onset factors from those actions alone), its templates and training F1."""
        mine = _subject_templates(s, wanted, folds, templates)
        held = _held_out(s, folds)
        train_subjects = [x for x in subjects if x not in held]
        train_subjects = spread(train_subjects, max_train)  # onset factors from these
        clf = _subject_classifier(s, mine, datasets, folds)

        train = [session_of(x, [t.action for t in mine]) for x in train_subjects]
        # a training subject who lacks one of these actions is left out
        train = [x for x in train if set(x.actions) == {t.action for t in mine}]
        chosen, best = choose_factors(
            len(mine), grid, monitor_cfg.onset_factor,
            lambda f, mine=mine, clf=clf, train=train: threshold_key(
                mine, f, train, monitor_cfg, clf, design), per_template)
        judges = {t.action: assessors[t.action, _fold_of(s, folds[t.action])]
                  for t in mine if assessors and (t.action, _fold_of(s, folds[t.action]))
                  in assessors}
        mine = [replace(t, onset_factor=f) for t, f in zip(mine, chosen, strict=True)]
        return design(mine, monitor_cfg, clf, judges), mine, best[0]

    rows, matches, monitors, results = [], [], {}, []
    for s in subjects:
        mon, mine, best_f1 = monitor_of(s, actions)
        sess = session_of(s, actions)
        monitors[s] = mon
        action, segment, events, us = metrics.run(mon, sess)
        results.append(_result(s, sess, events, us))
        row = metrics.score(sess, action, segment, events)
        ca, cs = metrics.ceiling(mine, sess)
        fa, fs = metrics.final_labels(mine, sess, events)
        cfa, cfs = metrics.ceiling(mine, sess, final=True)
        row.update(fold=int(folds[actions[0]][folds[actions[0]].subject == s].fold.iloc[0])
                   if s in set(folds[actions[0]].subject) else -1,
                   templates=len(mine), us_per_frame=us, training_f1=best_f1,
                   **{f"onset_factor_{t.action}": t.onset_factor for t in mine},
                   ceiling_agreement=metrics.agreement(sess, ca, cs),
                   ceiling_agreement_movement=metrics.agreement(sess, ca, cs, movement=True),
                   label_agreement_final=metrics.agreement(sess, fa, fs),
                   ceiling_agreement_final=metrics.agreement(sess, cfa, cfs))
        rows.append(row)
        m, _ = metrics.match(sess, events)
        matches.append(m.assign(subject=s))
        if progress is not None:
            progress(f"sessions: {s} F1 {row['f1']:.3f} (onset_factor "
                     f"{', '.join(f'{t.action} {t.onset_factor}' for t in mine)})")
    table = pd.DataFrame(rows)
    per_fold = table.groupby("fold").agg(
        repetitions=("repetitions", "sum"), detections=("detections", "sum"),
        matched=("matched", "sum"), false_alarms=("false_alarms", "sum"),
        idle_min=("idle_min", "sum"), action_accuracy=("action_accuracy", "mean"),
        label_agreement=("label_agreement", "mean"),
        ceiling_agreement=("ceiling_agreement", "mean"),
        label_agreement_movement=("label_agreement_movement", "mean"),
        ceiling_agreement_movement=("ceiling_agreement_movement", "mean"),
        label_agreement_final=("label_agreement_final", "mean"),
        ceiling_agreement_final=("ceiling_agreement_final", "mean")).reset_index()
    per_fold["precision"] = per_fold.matched / per_fold.detections
    per_fold["recall"] = per_fold.matched / per_fold.repetitions
    per_fold["f1"] = 2 * per_fold.matched / (per_fold.detections + per_fold.repetitions)
    per_fold["false_alarms_per_idle_min"] = per_fold.false_alarms / per_fold.idle_min
    all_matches = pd.concat(matches, ignore_index=True)
    tot = table[["repetitions", "detections", "matched", "false_alarms", "idle_min"]].sum()
    summary = pd.DataFrame([{
        "subjects": len(table), "repetitions": int(tot.repetitions),
        "precision": tot.matched / tot.detections, "recall": tot.matched / tot.repetitions,
        "f1": 2 * tot.matched / (tot.detections + tot.repetitions),
        "false_alarms_per_idle_min": tot.false_alarms / tot.idle_min,
        "action_accuracy": float((all_matches.action == all_matches.detected_action).mean()),
        "onset_delay_ms_median": float(all_matches.onset_delay_ms.median()),
        "first_delay_ms_median": float(all_matches.first_delay_ms.median()),
        "end_delay_ms_median": float(all_matches.end_delay_ms.median()),
        "label_agreement": float(table.label_agreement.mean()),
        "ceiling_agreement": float(table.ceiling_agreement.mean()),
        "label_agreement_movement": float(table.label_agreement_movement.mean()),
        "ceiling_agreement_movement": float(table.ceiling_agreement_movement.mean()),
        "label_agreement_final": float(table.label_agreement_final.mean()),
        "ceiling_agreement_final": float(table.ceiling_agreement_final.mean()),
        "us_per_frame_median": float(table.us_per_frame.median()),
        **metrics.correctness(all_matches)}])
    out = {"subjects": table, "matches": all_matches, "folds": per_fold, "summary": summary,
           # the leave-one-out columns in every run, empty without it: one table's columns
           "protocols": pd.DataFrame([{"protocol": "population",
                                       **open_set.study_figures(results),
                                       **dict.fromkeys(open_set.POOLED_COLUMNS, np.nan)}])}
    if leave_one_out:
        runs, rows = [], []
        for a in actions:
            kept = [b for b in actions if b != a]
            res = []
            for s in subjects:
                if s not in set(folds[a].subject) or not _subject_templates(s, kept, folds,
                                                                            templates):
                    continue
                mon, _, _ = monitor_of(s, kept)
                sess = session_of(s, actions)
                _, _, events, us = metrics.run(mon, sess)
                res.append(_result(s, sess, events, us))
            if res:
                runs.append((a, kept, res))
                rows.append({"left_out": a, **open_set.left_out_figures(res, a, kept)})
                if progress is not None:
                    progress(f"sessions: {a} left out, {rows[-1]['false_alarms']} false "
                             f"alarms on {rows[-1]['executions']} of its repetitions")
        if runs:
            pooled = open_set.pooled_figures(runs)
            rows.append({"left_out": "all", **open_set.pooled_row(pooled)})
            out["protocols"] = pd.concat([out["protocols"], pd.DataFrame(
                [{"protocol": "leave one movement out", **pooled}])], ignore_index=True)
        out["unknown"] = pd.DataFrame(rows, columns=["left_out", *open_set.LEFT_OUT_COLUMNS])
    return out, monitors


def _result(subject: str, sess, events, us: float) -> SessionResult:
    """A test subject's session as the physiotherapy study scores it."""
    return SessionResult(subject, "", sess.intervals(), list(events), sess.idle_intervals(),
                         sess.frame_rate, us, subject)


def frame_time(templates: Sequence[Template], session, repeats: int = 3) -> float:
    """Median microseconds per frame of a monitor with these templates on a session."""
    times = []
    frames = session.stream()
    for _ in range(repeats):
        mon = Monitor(templates)
        t0 = time.perf_counter()
        for f in frames:
            mon.push(f)
        times.append((time.perf_counter() - t0) / session.n_frames * 1e6)
    return float(np.median(times))


def with_incorrect(files: Mapping[str, ActionFiles], datasets: Mapping[str, Dataset],
                   folds: Mapping[str, pd.DataFrame], templates, progress=None):
    """Each action's correct and incorrect repetitions in one data set, the folds table
    extended to the incorrect ones (a subject's fold), and an assessor per (action, fold)
    fit on that fold's training subjects: the fold's template with the paper's CMA-ES
    weights and the recursion they were optimised for (WOOE-DTW's)."""
    merged, tables, assessors = {}, {}, {}
    for a, ok in datasets.items():
        if files[a].incorrect is None:
            raise ValueError(f"{a}: no incorrect executions among the inputs")
        bad = load(files[a].incorrect)
        table = folds[a]
        fold_of = dict(zip(table.subject, table.fold, strict=False))
        extra = pd.DataFrame([{"recording": r.id, "subject": r.subject,
                               "fold": fold_of[r.subject]} for r in bad
                              if r.subject in fold_of])
        tables[a] = pd.concat([table, extra], ignore_index=True)
        good = tuple(r if r.correct is not None else replace(r, correct=True) for r in ok)
        merged[a] = replace(ok, recordings=good + tuple(r for r in bad if r.subject in fold_of))
        for f in sorted(table.fold.unique()):
            train = sorted(set(table[table.fold != f].subject))
            w = files[a].fold_weights(int(f), PAPER_RECURSION)
            assessors[a, int(f)] = fit_assessor(
                replace(templates[a, int(f)], weights=w.values,
                        path_weighting=w.path_weighting), ok, bad, train)
            if progress is not None:
                progress(f"sessions: {a} fold {f} assessor fit")
    return merged, tables, assessors


def run_files(files: Mapping[str, ActionFiles], out, mirror: Sequence[str] = (),
              session_settings: Mapping | None = None,
              monitor_settings: Mapping | None = None, grid=DEFAULT_GRID,
              spring_grid=SPRING_GRID, progress=None, assess: bool = False,
              turning: tuple[float, float] | None = None,
              recursion: str = "plain", leave_one_out: bool = False
              ) -> dict[str, pd.DataFrame]:
    """`session_study` on the finished per-action studies `files` (by action; the
    `layout.ActionFiles` a rule declared, or ``Results(root).action_files``); tables into
    `out` (subjects.csv, matches.csv, folds.csv, summary.csv, timing.csv) and figures into
    `out/figures` (the first subject's session timeline, the delay distributions), each
    with its CSV. With `assess`, sessions mix correct and incorrect repetitions (each
    action's `ActionFiles.incorrect`) and the monitor judges each one (`with_incorrect`).
    The follower runs `recursion` ("plain" or "plw") with the CMA-ES weights optimised
    for it; with `turning` = ``(lag_s, gain)`` it (and the true-start ceiling) compares
    pose and turning with each fold's "turning-plain" weights. protocols.csv gives both
    designs in the physiotherapy study's figures; with `leave_one_out`, the monitor once
    more per action without it (`session_study`): a row of protocols.csv, and
    unknown.csv."""
    out = Path(out)
    actions = list(files)
    check_mirror(mirror, actions)
    datasets = {a: load(f.dataset).renamed(a) for a, f in files.items()}
    folds = {a: read_folds(f.folds, datasets[a]) for a, f in files.items()}
    tmpl = study_templates(files, datasets, folds, mirror, recursion, turning=turning)
    assessors = None
    if assess:
        datasets, folds, assessors = with_incorrect(files, datasets, folds, tmpl, progress)
    scfg = SessionConfig.from_dict(dict(session_settings or {}))
    mcfg = MonitorConfig.from_dict(dict(monitor_settings or {}))
    tables, monitors = session_study(datasets, folds, tmpl, scfg, mcfg, grid, progress,
                                     assessors=assessors, leave_one_out=leave_one_out)
    # plain SPRING with one threshold for all templates: per template, its training F1
    # picks lenient onset factors that fire on other actions (test F1 0.42 against 0.69)
    spring, _ = session_study(datasets, folds, tmpl, scfg, mcfg, spring_grid, progress,
                              SpringMonitor, per_template=False)
    tables["summary"] = pd.concat([tables["summary"].assign(design="detect and follow"),
                                   spring["summary"].assign(design="SPRING only")],
                                  ignore_index=True)
    tables["spring_subjects"] = spring["subjects"]
    tables["protocols"] = pd.concat(
        [tables["protocols"].assign(design="detect and follow"),
         spring["protocols"].assign(design="SPRING only")], ignore_index=True)
    tables["protocols"].insert(1, "design", tables["protocols"].pop("design"))
    subject = tables["subjects"].subject.iloc[0]
    sess = make_session({a: datasets[a] for a in actions
                         if subject in set(folds[a].subject)}, subject, scfg)
    mine = _subject_templates(subject, actions, folds, tmpl)
    tables["timing"] = pd.DataFrame([
        {"templates": len(mine), "variants": sum(len(t.variants()) for t in mine),
         "us_per_frame": frame_time(mine, sess)},
        {"templates": 1, "variants": len(mine[0].variants()),
         "us_per_frame": frame_time(mine[:1], sess)}])
    tables["headline"] = headline.live_headline(tables["summary"])
    for name, table in tables.items():
        atomic_write_csv(out / f"{name}.csv", table)
    from . import plots as fig

    mon = monitors[subject]  # its templates with the onset factors chosen for it
    mine = mon.templates
    action, segment, events, _ = metrics.run(mon, sess)
    fig.session_timeline(sess, action, segment, events, out / "figures" / "timeline.png",
                         out / "figures" / "timeline.csv", metrics.ceiling(mine, sess),
                         metrics.final_labels(mine, sess, events))
    fig.delays(tables["matches"], out / "figures" / "delays.png",
               out / "figures" / "delays.csv")
    return tables
