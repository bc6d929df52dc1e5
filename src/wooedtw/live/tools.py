"""Templates of a finished study, for `wooedtw templates`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ..data.recording import load
from .classify import ActionClassifier
from .evaluate import DEFAULT_GRID, choose_factors, fold_template, spread, threshold_key
from .monitor import MonitorConfig
from .sessions import SessionConfig, make_session
from .templates import Template, make_template


def templates_of_study(results, actions: Sequence[str], fold: str = "0",
                       mirror: Sequence[str] = (), iterations: int = 300,
                       turning: tuple[float, float] | None = None,
                       ) -> tuple[list[Template], ActionClassifier | None]:
    """One template per action, from fold `fold`'s reference and CMA-ES weights (trained
    on that fold's training subjects), or with ``fold='all'`` from every subject (medoid
    reference and CMA-ES weights computed here); plus the classifier of the same subjects
    (None for one action). With `turning` = ``(lag_s, gain)`` (a fold only) the follower
    compares pose and turning with the fold's ``weights-cma-turning-plain.json``."""
    from ..study.scoring import choose_reference
    from ..study.weights import CMAConfig, optimise_weights

    results = Path(results)
    templates, train_reps = [], {}
    for action in actions:
        ds = load(results / action / "dataset").renamed(action)
        if fold == "all":
            if turning is not None:
                raise ValueError("--turning: needs a fold's turning weights (--fold N)")
            ids = [r.id for r in ds]
            ref, _ = choose_reference(ds, ids)
            r = ds[ref]
            pairs = [(x.rotations, r.rotations, x.segments, r.segments) for x in ds
                     if x.id != ref]
            weights = optimise_weights(pairs, CMAConfig(iterations=iterations)).weights
            template = make_template(ds, ref, weights, ids[::2], mirror=action in mirror,
                                     action=action)
        else:
            try:
                k = int(fold)
            except ValueError:
                raise ValueError(f"--fold: {fold!r} is not a fold number or 'all'") from None
            table = pd.read_csv(results / action / "folds.csv", dtype={"subject": str})
            if k not in set(table.fold):
                raise ValueError(f"--fold: {action} has no fold {k}")
            template, ids = fold_template(results, action, ds, table, k, action in mirror,
                                          turning=turning)
        templates.append(template)
        train_reps[action] = [ds[i].rotations for i in ids]
    clf = ActionClassifier.fit(train_reps) if len(actions) > 1 else None
    return templates, clf


def _made_from(results: Path, action: str, ds, fold: str) -> list[str]:
    """The subjects a template of `action` is made from: fold `fold`'s training subjects
    (``results/<action>/folds.csv``), or all of `ds` for ``fold='all'``."""
    if fold == "all":
        return list(ds.subjects)
    table = pd.read_csv(results / action / "folds.csv", dtype={"subject": str})
    return sorted(set(table[table.fold != int(fold)].subject))


def assessors_of_study(results, templates: Sequence[Template], fold: str = "0",
                       progress=None) -> list:
    """An assessor per template whose action has incorrect executions in the study
    (``results/<action>/incorrect``, from the assessment rules), fit on the same subjects
    as the template (fold `fold`'s training subjects, or all); WOOE-DTW's recursion."""
    from dataclasses import replace

    from ..assess.evaluate import fit_assessor

    results = Path(results)
    out = []
    for t in templates:
        bad_dir = results / t.action / "incorrect"
        if not bad_dir.is_dir():
            raise ValueError(f"{bad_dir}: missing (run the assessment rules for "
                             f"{t.action} first, or leave out --assess)")
        ok = load(results / t.action / "dataset")
        subjects = _made_from(results, t.action, ok, fold)
        out.append(fit_assessor(replace(t, path_weighting=True), ok, load(bad_dir),
                                subjects))
        if progress is not None:
            progress(f"{t.action}: assessor fit on {len(subjects)} subjects")
    return out


def thresholds_of_study(results, templates: Sequence[Template], classifier=None,
                        fold: str = "0", grid: Sequence[float] = DEFAULT_GRID,
                        session: SessionConfig | None = None,
                        config: MonitorConfig | None = None, max_sessions: int = 10,
                        progress=None) -> tuple[list[Template], tuple]:
    """The templates with each one's `onset_factor` chosen from `grid` as the live study
    does (`choose_factors`, one template at a time by the pooled F1, then the label
    agreement): on continuous sessions (`make_session`) of the subjects the templates were
    made from (fold `fold`'s training subjects, or all) who did every action, at most
    `max_sessions` of them. Returns the templates and the chosen key (F1, agreement)."""
    from dataclasses import replace

    results = Path(results)
    config = config or MonitorConfig()
    datasets = {t.action: load(results / t.action / "dataset").renamed(t.action)
                for t in templates}
    subjects = sorted(set.intersection(*(set(_made_from(results, a, ds, fold))
                                         for a, ds in datasets.items())))
    if not subjects:
        raise ValueError("--thresholds: no subject of these templates did every action")
    subjects = spread(subjects, max_sessions)
    sessions = [make_session(datasets, s, session or SessionConfig()) for s in subjects]
    factors, key = choose_factors(
        len(templates), grid, config.onset_factor,
        lambda f: threshold_key(templates, f, sessions, config, classifier))
    if progress is not None:
        progress(f"thresholds on the sessions of {len(sessions)} subjects: "
                 f"{', '.join(f'{t.action} {f}' for t, f in zip(templates, factors, strict=True))}"
                 f" (F1 {key[0]:.3f}, label agreement {key[1]:.3f})")
    return [replace(t, onset_factor=f) for t, f in zip(templates, factors, strict=True)], key
