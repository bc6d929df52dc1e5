"""Templates of a finished study, for `wooedtw templates`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ..data.recording import load
from .classify import ActionClassifier
from .evaluate import fold_template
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
        subjects = ok.subjects
        if fold != "all":
            table = pd.read_csv(results / t.action / "folds.csv", dtype={"subject": str})
            subjects = sorted(set(table[table.fold != int(fold)].subject))
        out.append(fit_assessor(replace(t, path_weighting=True), ok, load(bad_dir),
                                subjects))
        if progress is not None:
            progress(f"{t.action}: assessor fit on {len(subjects)} subjects")
    return out
