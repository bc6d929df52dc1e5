"""What a finished study hands to an app: templates, the classifier, assessors and the
onset factors chosen for them (`wooedtw.fitting.onsets`), for ``wooedtw templates``.

A template comes either from one study fold (its reference and CMA-ES weights, trained on
that fold's training subjects: ``fold=k``) or from every subject (``fold=None``: the
medoid reference and CMA-ES weights computed here); the classifier, the assessors and
the onset factors are then fit on the same subjects.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from ..data.recording import load
from ..data.sessions import SessionConfig, make_session
from ..fitting.onsets import DEFAULT_GRID, choose_factors, spread, threshold_key
from ..fitting.weights import CMAConfig, optimise_weights
from ..live.assessor import fit_assessor
from ..live.classify import ActionClassifier
from ..live.monitor import MonitorConfig
from ..live.open_set import own_costs
from ..live.template import Template, make_template
from .folds import fold_checked
from .layout import FOLLOWER_RECURSIONS, PAPER_RECURSION, Results, read_folds
from .live_sessions import check_mirror, fold_template
from .scoring import choose_reference, recursion_kwargs


def templates_of_study(results, actions: Sequence[str], fold: int | None = 0,
                       mirror: Sequence[str] = (), iterations: int = 300,
                       turning: tuple[float, float] | None = None,
                       variant: str = PAPER_RECURSION,
                       ) -> tuple[list[Template], ActionClassifier | None]:
    """One template per action, from fold `fold`'s reference and the CMA-ES weights of
    `variant` (its recursion travels with them), or with ``fold=None`` from every subject
    (medoid reference, CMA-ES weights for the recursion `variant` computed here, with
    `iterations`); plus the classifier of the same subjects (None for one action). With
    `turning` = ``(lag_s, gain)`` (a fold only) the follower compares pose and turning
    with the fold's "turning-plain" weights."""
    check_mirror(mirror, actions)
    layout = Results(results)
    templates, train_reps = [], {}
    for action in actions:
        ds = load(layout.dataset(action)).renamed(action)
        if fold is None:
            if turning is not None:
                raise ValueError("--turning: needs a fold's turning weights (--fold N)")
            ids = [r.id for r in ds]
            ref, _ = choose_reference(ds, ids)
            r = ds[ref]
            pairs = [(x.rotations, r.rotations, x.segments, r.segments) for x in ds
                     if x.id != ref]
            if variant not in FOLLOWER_RECURSIONS:
                raise ValueError(f"--recursion: {variant!r} is not a follower's recursion "
                                 f"({sorted(FOLLOWER_RECURSIONS)})")
            weights = optimise_weights(pairs, CMAConfig(iterations=iterations),
                                       **recursion_kwargs(variant)).weights
            template = make_template(ds, ref, weights, ids[::2], mirror=action in mirror,
                                     action=action,
                                     path_weighting=FOLLOWER_RECURSIONS[variant])
            # every execution's whole-body cost: the monitor rejects what is not this
            # action by their spread (`wooedtw.live.open_set`; a fold's template has them)
            template = replace(template, own_costs=own_costs(template, list(ds)))
        else:
            table = read_folds(layout.folds(action), ds)
            fold_checked(table, fold, f"--fold ({action})")
            files = layout.action_files(action, [fold], variants=(
                variant, *(("turning-plain",) if turning else ())))
            template, ids = fold_template(files, ds, table, fold, action in mirror,
                                          variant, turning=turning)
        templates.append(template)
        train_reps[action] = [ds[i].rotations for i in ids]
    clf = ActionClassifier.fit(train_reps) if len(actions) > 1 else None
    return templates, clf


def made_from(results, action: str, fold: int | None) -> list[str]:
    """The subjects a template of `action` is made from: fold `fold`'s training subjects,
    or every subject of the data set (``fold=None``)."""
    layout = Results(results)
    if fold is None:
        return list(load(layout.dataset(action)).subjects)
    table = read_folds(layout.folds(action))
    return sorted(set(table[table.fold != fold].subject))


def assessors_of_study(results, templates: Sequence[Template], fold: int | None = 0,
                       progress=None) -> list:
    """An assessor per template whose action has incorrect executions in the study
    (``results/<action>/incorrect``, from the assessment rules), fit on the same subjects
    as the template, with the paper's CMA-ES weights and their recursion (path-length
    weighting) on the template's reference."""
    layout = Results(results)
    out = []
    for t in templates:
        bad_dir = layout.incorrect(t.action)
        if not bad_dir.is_dir():
            raise ValueError(f"{bad_dir}: missing (run the assessment rules for "
                             f"{t.action} first, or leave out --assess)")
        ok = load(layout.dataset(t.action))
        subjects = made_from(results, t.action, fold)
        judge = t if fold is None else _with_paper_weights(layout, t, fold)
        out.append(fit_assessor(judge, ok, load(bad_dir), subjects))
        if progress is not None:
            progress(f"{t.action}: assessor fit on {len(subjects)} subjects")
    return out


def _with_paper_weights(layout: Results, t: Template, fold: int) -> Template:
    w = layout.action_files(t.action, [fold]).fold_weights(fold, PAPER_RECURSION)
    return replace(t, weights=w.values, path_weighting=w.path_weighting)


def onset_factors_of_study(results, templates: Sequence[Template], classifier=None,
                        fold: int | None = 0, grid: Sequence[float] = DEFAULT_GRID,
                        session: SessionConfig | None = None,
                        config: MonitorConfig | None = None, max_sessions: int = 10,
                        progress=None) -> tuple[list[Template], tuple]:
    """The templates with each one's `onset_factor` chosen from `grid` as the live study
    does (`choose_factors`, one template at a time by the pooled F1, then the label
    agreement): on continuous sessions (`make_session`) of the subjects the templates were
    made from (fold `fold`'s training subjects, or all) who did every action, at most
    `max_sessions` of them. Returns the templates and the chosen key (F1, agreement)."""
    layout = Results(results)
    config = config or MonitorConfig()
    datasets = {t.action: load(layout.dataset(t.action)).renamed(t.action) for t in templates}
    subjects = sorted(set.intersection(*(set(made_from(results, a, fold))
                                         for a in datasets)))
    if not subjects:
        raise ValueError("--choose-onset: no subject of these templates did every action")
    subjects = spread(subjects, max_sessions)
    sessions = [make_session(datasets, s, session or SessionConfig()) for s in subjects]
    factors, key = choose_factors(
        len(templates), grid, config.onset_factor,
        lambda f: threshold_key(templates, f, sessions, config, classifier))
    if progress is not None:
        progress(f"onset factors on the sessions of {len(sessions)} subjects: "
                 f"{', '.join(f'{t.action} {f}' for t, f in zip(templates, factors, strict=True))}"
                 f" (F1 {key[0]:.3f}, label agreement {key[1]:.3f})")
    return [replace(t, onset_factor=f) for t, f in zip(templates, factors, strict=True)], key
