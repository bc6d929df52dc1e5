"""The assessment study: correct or incorrect, per action, on test subjects only.

Protocol, per action and study fold f (the per-action study's subject-grouped folds; a
subject's incorrect repetitions go to the fold of its correct ones):

- **template**: fold f's reference and CMA-ES weights (training subjects only) and the
  recursion those weights were optimised for (the paper's: path-length weighting);
  mirrored executions allowed for the actions in `mirror`;
- **training rows**: every correct and incorrect repetition of the training subjects but
  the reference itself; **test rows**: the test subjects' repetitions;
- **methods**, each fit on the training rows only:

  ``assessor``            alignment features (`features`) -> `model.Assessor`
  ``assessor-uniform``    the same with uniform instead of optimised joint weights
  ``assessor-50%``, ...   the same on the first 50 % (75 %) of each repetition's frames
  ``cost-threshold``      the alignment's D / L against a threshold (best balanced
                          accuracy on the training rows)
  ``no-alignment``        per-joint range of motion and duration, logistic regression
  ``personal-k1``, ...    the test subject's own k correct repetitions as reference (their
                          medoid) and normalisation (features minus those of the k), held
                          out of its test rows; the classifier learnt the same way on the
                          training subjects

Per (action, fold, method): balanced accuracy, ROC AUC and the confusion matrix.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd

from ..data.files import atomic_write_csv
from ..data.recording import Dataset, load
from ..data.synth import FAULTS, fault_of
from ..dtw.alignment import align
from ..dtw.labels import transfer_labels
from ..live.assessor import C_GRID, Assessor, LinearModel, _Rep, _repetitions, _side
from ..live.repetition_features import (
    FeatureMaker,
    align_repetition,
    default_axis_names,
    free_features,
    rotvec_deg,
)
from ..live.template import Template
from ..settings import Settings
from . import assessment_plots as fig
from . import headline
from .layout import ActionFiles, FoldWeights, read_folds

POPULATION = "assessor"


@dataclass(frozen=True)
class AssessmentConfig(Settings):
    """Settings of the assessment study (config key ``assessment``)."""

    section: ClassVar[str] = "assessment.settings"

    prefixes: tuple[float, ...] = (0.5, 0.75)  #: decide early, at these shares of a rep
    personal: tuple[int, ...] = (1, 3)  #: k correct repetitions of the person as reference
    seed: int = 1  #: which repetitions make a personal reference; the classifier's seed
    feedback_sample: int = 6  #: incorrect test repetitions per action in the feedback plot
    c_grid: tuple[float, ...] = C_GRID  #: logistic regressions' C, by grouped CV on training

    def check(self) -> None:
        if any(not 0 < p < 1 for p in self.prefixes):
            raise ValueError(f"prefixes: shares in (0, 1), got {list(self.prefixes)}")
        if any(k < 1 for k in self.personal):
            raise ValueError(f"personal: k >= 1, got {list(self.personal)}")
        if self.seed == 0:
            raise ValueError("seed: must be a non-zero integer")
        if not self.c_grid or min(self.c_grid) <= 0:
            raise ValueError(f"c_grid: positive values, got {list(self.c_grid)}")
        if not 0 <= self.feedback_sample <= 1000:
            raise ValueError(f"feedback_sample: must be in [0, 1000], got "
                             f"{self.feedback_sample}")


def balanced_threshold(score: np.ndarray, incorrect: np.ndarray) -> float:
    """The threshold on `score` (higher = more likely incorrect) with the best balanced
    accuracy; midway between neighbouring scores."""
    s = np.sort(np.unique(score))
    cands = np.concatenate([[s[0] - 1], (s[1:] + s[:-1]) / 2, [s[-1] + 1]])
    y = np.asarray(incorrect, dtype=bool)
    best = max(cands, key=lambda c: _balanced(score >= c, y))
    return float(best)


def _balanced(pred: np.ndarray, y: np.ndarray) -> float:
    tpr = pred[y].mean() if y.any() else 0.0
    tnr = (~pred[~y]).mean() if (~y).any() else 0.0
    return 0.5 * (tpr + tnr)


def metrics_of(table: pd.DataFrame) -> dict:
    """Balanced accuracy, ROC AUC and the confusion matrix of prediction rows (columns
    ``correct``, ``p_incorrect``, ``judged_correct``); positive = incorrect."""
    from sklearn.metrics import roc_auc_score

    y = ~table.correct.to_numpy(bool)
    pred = ~table.judged_correct.to_numpy(bool)
    auc = (roc_auc_score(y, table.p_incorrect) if 0 < y.sum() < len(y) else np.nan)
    return {"n": len(table), "balanced_accuracy": _balanced(pred, y), "roc_auc": auc,
            "tp": int((pred & y).sum()), "fn": int((~pred & y).sum()),
            "fp": int((pred & ~y).sum()), "tn": int((~pred & ~y).sum())}


def _template(ds: Dataset, reference: str, weights: FoldWeights, mirror: bool,
              action: str) -> Template:
    ref = ds[reference]
    return Template(action, ref.rotations, np.asarray(ref.segments), tuple(ds.segment_names),
                    tuple(ds.joint_names), np.asarray(weights.values, dtype=np.float64),
                    ref.frame_rate, reference, weights.path_weighting, mirror,
                    reflection=ds.mirror() if mirror else ds.reflection)


def _rows(table: pd.DataFrame, method: str, reps: Sequence[_Rep], p: np.ndarray,
          threshold: float, fold: int) -> None:
    for r, pi in zip(reps, p, strict=True):
        table.append({"fold": fold, "method": method, "recording": r.id,
                      "subject": r.subject, "correct": r.correct, "p_incorrect": float(pi),
                      "judged_correct": bool(pi < threshold)})


def assess_action(action: str, correct: Dataset, incorrect: Dataset, folds: pd.DataFrame,
                  fold_files: Mapping[int, tuple[str, FoldWeights]],
                  cfg: AssessmentConfig | None = None, mirror: bool = False,
                  axis_names: Sequence[str] | None = None,
                  progress: Callable[[str], None] | None = None) -> dict[str, pd.DataFrame]:
    """Run the module's protocol for one action.

    Parameters
    ----------
    correct, incorrect : Dataset
        The action's correct and incorrect repetitions (same subjects and joints).
    folds : DataFrame
        The per-action study's folds (recording, subject, fold) of the correct ones.
    fold_files : mapping fold -> (reference id, CMA-ES weights with their recursion)

    Returns
    -------
    dict of DataFrame
        ``predictions`` (fold, method, recording, subject, correct, p_incorrect, side,
        judged_correct), ``feedback`` (each incorrect test repetition's feedback lines
        from the assessor), ``deviation`` (mean |z| per joint and segment, correct vs
        incorrect test repetitions) and ``skipped`` (incorrect recordings of subjects
        without a fold).
    """
    cfg = cfg or AssessmentConfig()
    if correct.joint_names != incorrect.joint_names:
        raise ValueError(f"{action}: the incorrect recordings have other joints")
    fold_of = dict(zip(folds.subject.astype(str), folds.fold.astype(int), strict=False))
    reps = [r for r in _repetitions(correct, incorrect) if r.subject in fold_of]
    skipped = pd.DataFrame({"recording": [r.id for r in incorrect
                                          if r.subject not in fold_of]})
    axes = tuple(axis_names or default_axis_names(correct.joint_names))
    free = np.array([free_features(r.frames, r.frame_rate, r.missing) for r in reps])
    rows, feedback, deviation, assessors, sides = [], [], [], {}, []
    prefixes = tuple(cfg.prefixes) + (1.0,)
    for fold, (ref_id, weights) in sorted(fold_files.items()):
        tmpl = _template(correct, ref_id, weights, mirror, action)
        maker = FeatureMaker(tmpl)
        test = np.array([fold_of[r.subject] == fold for r in reps])
        train = ~test & np.array([r.id != ref_id for r in reps])
        feats = {p: [] for p in prefixes}
        uni, flips = [], []
        for r in reps:
            al = align_repetition(tmpl, r.frames, r.missing, prefixes)
            for p in prefixes:
                feats[p].append(maker.features(al, p))
            flips.append(al.mirrored)
            sides.append((fold, r.id, "mirrored" if al.mirrored else "as recorded"))
            uni.append(maker.features(align_repetition(tmpl, r.frames, r.missing,
                                                       uniform=True)))
        feats = {p: np.array(v) for p, v in feats.items()}
        uni = np.array(uni)
        y = np.array([not r.correct for r in reps])
        groups = np.array([r.subject for r in reps])
        test_reps = [r for r, t in zip(reps, test, strict=True) if t]
        assessor = Assessor.fit(tmpl, feats[1.0][train], y[train], groups[train],
                                axis_names=axes, seed=cfg.seed, grid=cfg.c_grid)
        _rows(rows, POPULATION, test_reps, assessor.model.probability(feats[1.0][test]),
              0.5, fold)
        uniform = Assessor.fit(tmpl, uni[train], y[train], groups[train], axis_names=axes,
                               uniform=True, seed=cfg.seed, grid=cfg.c_grid)
        _rows(rows, "assessor-uniform", test_reps, uniform.model.probability(uni[test]), 0.5,
              fold)
        for p in cfg.prefixes:
            m = LinearModel.fit(feats[p][train], y[train], groups[train], cfg.seed, cfg.c_grid)
            _rows(rows, f"assessor-{p:.0%}", test_reps, m.probability(feats[p][test]), 0.5,
                  fold)
        cost = feats[1.0][:, -1]
        c = balanced_threshold(cost[train], y[train])
        _rows(rows, "cost-threshold", test_reps, _squash(cost[test], c), 0.5, fold)
        m = LinearModel.fit(free[train], y[train], groups[train], cfg.seed, cfg.c_grid)
        _rows(rows, "no-alignment", test_reps, m.probability(free[test]), 0.5, fold)
        for k in cfg.personal:
            _personal(rows, reps, test, train, fold, k, tmpl, cfg)
        _explain(feedback, deviation, assessor, feats[1.0], reps, test, flips, fold)
        assessors[fold] = assessor
        if progress is not None:
            progress(f"{action}: fold {fold} assessed ({int(test.sum())} test repetitions)")
    feedback = pd.DataFrame(feedback)
    side = pd.DataFrame(sides, columns=["fold", "recording", "side"])  # the side aligned
    predictions = pd.DataFrame(rows).merge(side, on=["fold", "recording"], how="left")
    return {"predictions": predictions, "feedback": feedback,
            "deviation": pd.DataFrame(deviation), "skipped": skipped,
            "curves": _curves(feedback, reps, assessors, cfg)}


def _curves(feedback: pd.DataFrame, reps, assessors, cfg: AssessmentConfig) -> pd.DataFrame:
    """For a seeded sample of incorrect test repetitions, the joint and axis of their first
    feedback line over time: the repetition's excursion from rest and the reference's at
    the matched frame, with the reference's segment (the feedback-check figure's data)."""
    if feedback.empty:
        return pd.DataFrame()
    first = feedback[feedback["rank"] == 1]
    ids = sorted(first.recording.unique())
    pick = np.random.default_rng(cfg.seed).choice(len(ids), min(cfg.feedback_sample,
                                                                len(ids)), replace=False)
    by_id = {r.id: r for r in reps}
    out = []
    for rid in sorted(ids[i] for i in pick):
        line = first[first.recording == rid].iloc[0]
        a = assessors[int(line.fold)]
        t = a.template
        al = align_repetition(t, by_id[rid].frames, by_id[rid].missing)
        maker = a._maker
        path = al.paths[1.0]
        j = t.joint_names.index(_side(t, line.joint, al.mirrored))
        c = list(a.axis_names).index(line.axis)
        mine = rotvec_deg(maker.relative_input(al.frames, path)[:, j])[:, c]
        matched = np.empty(len(al.frames), dtype=np.int64)
        matched[path[:, 0]] = path[:, 1]  # the last reference frame each input frame met
        for i in range(len(al.frames)):
            out.append({"recording": rid, "fold": int(line.fold), "text": line.text,
                        "joint": line.joint, "axis": line.axis, "named_segment": line.segment,
                        "time_s": i / t.frame_rate, "repetition_deg": mine[i],
                        "reference_deg": maker.ref_excursion[matched[i], j, c],
                        "segment": t.segment_names[maker.segments[matched[i]]]})
    return pd.DataFrame(out)


def _squash(score: np.ndarray, threshold: float) -> np.ndarray:
    """A score and its threshold as a pseudo-probability (0.5 at the threshold), so every
    method's rows read the same; the order, and so the ROC, is the score's."""
    spread = np.std(score) or 1.0
    return 1.0 / (1.0 + np.exp(-(score - threshold) / spread))


def _personal(rows, reps, test, train, fold, k, tmpl: Template, cfg: AssessmentConfig):
    """The personal-reference variant with k correct repetitions per subject."""
    feats, labels, groups, which = [], [], [], []
    for s in sorted({r.subject for r in reps}):
        mine = [i for i, r in enumerate(reps) if r.subject == s]
        is_test = bool(test[mine[0]])
        if not is_test and not train[mine].any():
            continue
        ok = [i for i in mine if reps[i].correct]
        if len(ok) <= k:
            continue
        seed = [cfg.seed, fold, k, int("".join(ch for ch in s if ch.isdigit()) or 0)]
        chosen = sorted(np.random.default_rng(seed).choice(ok, size=k, replace=False))
        ref = _medoid([reps[i] for i in chosen], tmpl)
        own = Template(tmpl.action, ref.frames, _labels(ref, tmpl), tmpl.segment_names,
                       tmpl.joint_names, tmpl.weights, tmpl.frame_rate, ref.id,
                       tmpl.path_weighting, False)
        maker = FeatureMaker(own)

        def f(i, own=own, maker=maker):
            return maker.features(align_repetition(own, reps[i].frames, reps[i].missing))

        # how the person's own correct repetitions depart from their reference (the
        # reference itself only when it is the one: its features against itself)
        others = [i for i in chosen if reps[i].id != ref.id] or chosen
        with warnings.catch_warnings():  # a segment no chosen repetition reached: NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            base = np.nanmean(np.array([f(i) for i in others]), axis=0)
        for i in mine:
            if i in chosen:
                continue
            feats.append(f(i) - base)
            labels.append(not reps[i].correct)
            groups.append(s)
            which.append(i)
    if not which:
        return  # nobody has more than k correct repetitions
    feats, labels, groups, which = map(np.array, (feats, labels, groups, which))
    is_test = test[which]
    if not is_test.any() or len(set(labels[~is_test])) < 2:
        return
    m = LinearModel.fit(feats[~is_test], labels[~is_test], groups[~is_test], cfg.seed,
                        cfg.c_grid)
    _rows(rows, f"personal-k{k}", [reps[i] for i in which[is_test]],
          m.probability(feats[is_test]), 0.5, fold)


def _medoid(chosen: Sequence[_Rep], tmpl: Template) -> _Rep:
    if len(chosen) == 1:
        return chosen[0]
    cost = np.zeros(len(chosen))
    for a, ra in enumerate(chosen):
        for b, rb in enumerate(chosen):
            if a != b:
                cost[a] += align(ra.frames, rb.frames, tmpl.weights, open_end=False,
                                 path_weighting=True).normalized_cost
    return chosen[int(np.argmin(cost))]


def _labels(rep: _Rep, tmpl: Template) -> np.ndarray:
    """Segments of a personal reference: transferred from the population template along
    their offline alignment (a test subject's own labels are not used)."""
    path = align(rep.frames, tmpl.reference, tmpl.weights, open_end=False,
                 path_weighting=tmpl.path_weighting).path
    return transfer_labels(path, tmpl.segments, len(rep.frames))


def _explain(feedback, deviation, assessor: Assessor, x, reps, test, flips, fold):
    t = assessor.template
    s_n, k = len(t.segment_names), len(t.joint_names)
    for i in np.flatnonzero(test):
        r = reps[i]
        dev = x[i, : s_n * k * 3].reshape(s_n, k, 3)
        z = np.abs((dev - assessor.normal_mean) / assessor.normal_sd)
        z = np.where(np.isfinite(z), z, np.nan).max(axis=2)
        for s in range(s_n):
            for j in range(k):
                deviation.append({"fold": fold, "recording": r.id, "correct": r.correct,
                                  "segment": t.segment_names[s], "joint": t.joint_names[j],
                                  "z": z[s, j]})
        if r.correct:
            continue
        v = assessor.verdict(x[i], flips[i])
        for rank, d in enumerate(v.feedback, start=1):
            feedback.append({"fold": fold, "recording": r.id, "subject": r.subject,
                             "p_incorrect": v.probability, "rank": rank,
                             "side": "mirrored" if flips[i] else "as recorded",
                             **d.as_dict()})


def fault_hits(feedback: pd.DataFrame, incorrect: Dataset) -> pd.DataFrame:
    """Where the faults are known (the synthetic generator's), per fault: how often the
    first feedback line, and any of them, names a joint the fault shows in."""
    fault = {r.id: fault_of(r) for r in incorrect}
    fb = feedback[feedback.recording.map(fault).fillna("").astype(bool)] \
        if not feedback.empty else feedback
    if fb.empty:
        return pd.DataFrame(columns=["fault", "repetitions", "first_line_hit", "any_line_hit"])
    fb = fb.assign(fault=fb.recording.map(fault))
    fb = fb.assign(hit=[j in FAULTS[f][1] for j, f in zip(fb.joint, fb.fault, strict=True)])
    rows = []
    for f, g in fb.groupby("fault"):
        first = g[g["rank"] == 1]
        rows.append({"fault": f, "repetitions": g.recording.nunique(),
                     "first_line_hit": float(first.hit.mean()),
                     "any_line_hit": float(g.groupby("recording").hit.any().mean())})
    return pd.DataFrame(rows)


def summarise(pred: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(per action, fold and method), (per action and method: mean and sd over folds and
    the pooled confusion matrix) and the paired comparisons of the assessor with every
    other method (per action: mean difference over folds, folds won)."""
    per_fold = pd.DataFrame([{"action": a, "fold": f, "method": m, **metrics_of(g)}
                             for (a, f, m), g in pred.groupby(["action", "fold", "method"])])
    out = []
    for (a, m), g in per_fold.groupby(["action", "method"], sort=False):
        pooled = metrics_of(pred[(pred.action == a) & (pred.method == m)])
        out.append({"action": a, "method": m,
                    "balanced_accuracy": g.balanced_accuracy.mean(),
                    "balanced_accuracy_sd": g.balanced_accuracy.std(ddof=1),
                    "roc_auc": g.roc_auc.mean(), "roc_auc_sd": g.roc_auc.std(ddof=1),
                    "pooled_balanced_accuracy": pooled["balanced_accuracy"],
                    "pooled_roc_auc": pooled["roc_auc"],
                    **{c: pooled[c] for c in ("n", "tp", "fn", "fp", "tn")}})
    summary = pd.DataFrame(out)
    paired = []
    for a, g in per_fold.groupby("action"):
        base = g[g.method == POPULATION].set_index("fold")
        for m in g.method.unique():
            if m == POPULATION:
                continue
            other = g[g.method == m].set_index("fold")
            common = base.index.intersection(other.index)
            d_ba = base.balanced_accuracy[common] - other.balanced_accuracy[common]
            d_auc = base.roc_auc[common] - other.roc_auc[common]
            paired.append({"action": a, "method": m, "folds": len(common),
                           "assessor_minus_method_balanced_accuracy": d_ba.mean(),
                           "assessor_minus_method_roc_auc": d_auc.mean(),
                           "folds_assessor_better": int((d_ba > 0).sum()),
                           "folds_tied": int((d_ba == 0).sum())})
    return per_fold, summary, pd.DataFrame(paired)


def within_subject(pred: pd.DataFrame) -> pd.DataFrame:
    """Is the difficulty between people? Per action and method: the ROC AUC within each
    test subject (their correct against their incorrect repetitions; mean and smallest)
    next to the pooled one, and how many subjects' correct repetitions the method judges
    incorrect on the whole (median probability >= 0.5)."""
    from sklearn.metrics import roc_auc_score

    rows = []
    for (a, m), g in pred.groupby(["action", "method"], sort=False):
        per = [roc_auc_score(~x.correct.astype(bool), x.p_incorrect)
               for _, x in g.groupby("subject") if x.correct.nunique() == 2]
        shifted = sum(bool(x[x.correct.astype(bool)].p_incorrect.median() >= 0.5)
                      for _, x in g.groupby("subject") if x.correct.any())
        y = ~g.correct.astype(bool)
        rows.append({"action": a, "method": m, "subjects": g.subject.nunique(),
                     "pooled_roc_auc": roc_auc_score(y, g.p_incorrect) if 0 < y.sum() < len(y)
                     else np.nan,
                     "within_subject_roc_auc_mean": float(np.mean(per)) if per else np.nan,
                     "within_subject_roc_auc_min": float(np.min(per)) if per else np.nan,
                     "subjects_whose_correct_look_incorrect": int(shifted)})
    return pd.DataFrame(rows)


def run_files(files: Mapping[str, ActionFiles], out, mirror: Sequence[str] = (),
              settings: Mapping | None = None, axes: Mapping[str, Sequence[str]] | None = None,
              progress=None) -> dict[str, pd.DataFrame]:
    """The assessment study on the finished per-action studies `files` (by action: the
    `layout.ActionFiles` a rule declared, with their incorrect executions). Tables into
    `out` (predictions, folds, summary, paired_tests, feedback, deviation), figures into
    `out/figures` (ROC curves, deviation profiles, feedback check), each with its CSV."""
    out = Path(out)
    actions = list(files)
    cfg = AssessmentConfig.from_dict(dict(settings or {}))
    tables: dict[str, list] = {"predictions": [], "feedback": [], "deviation": [],
                               "skipped": [], "curves": []}
    bad = {}
    for a in actions:
        ok = load(files[a].dataset)
        if files[a].incorrect is None:
            raise ValueError(f"{a}: no incorrect executions among the inputs")
        bad[a] = load(files[a].incorrect)
        folds = read_folds(files[a].folds, ok)
        per_fold = {int(f): (files[a].reference_id(int(f), ok),
                             files[a].fold_weights(int(f), ds=ok))
                    for f in sorted(folds.fold.unique())}
        res = assess_action(a, ok, bad[a], folds, per_fold, cfg, a in mirror,
                            (axes or {}).get(a), progress)
        for name, table in res.items():
            tables[name].append(table.assign(action=a))
    joined = {k: pd.concat(v, ignore_index=True) for k, v in tables.items()}
    curves = joined.pop("curves")
    joined["folds"], joined["summary"], joined["paired_tests"] = summarise(joined["predictions"])
    joined["within_subject"] = within_subject(joined["predictions"])
    hits = [fault_hits(joined["feedback"][joined["feedback"].action == a],
                       bad[a]).assign(action=a) for a in actions]
    joined["feedback_hits"] = pd.concat(hits, ignore_index=True)
    joined["headline"] = headline.assessment_headline(joined["summary"])
    for name, table in joined.items():
        atomic_write_csv(out / f"{name}.csv", table)
    figs = out / "figures"
    fig.roc_curves(joined["predictions"], figs / "roc.png", figs / "roc.csv")
    fig.deviation_profiles(joined["deviation"], figs / "deviation.png", figs / "deviation.csv")
    fig.feedback_check(curves, figs / "feedback.png", figs / "feedback.csv")
    return joined
