"""Whole runs of the protocol: one in memory, without files (`run_in_memory`), and two
finished runs side by side (`compare_runs`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import atomic_write_csv
from ..data.recording import Dataset, load
from ..fitting import weights as weights_mod
from . import folds as folds_mod
from . import scoring
from .layout import Results, read_folds, read_reference


def run_in_memory(ds: Dataset, n_folds: int = 5, seed: int = 1,
                  cma: Mapping | None = None, fractions: Sequence[float] | None = None,
                  diagonal_weight: float = 2.0, reference: str = "medoid",
                  ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The whole protocol for one data set without files: (scores, summary).

    The same steps as the workflow (folds, medoid reference, variance and CMA-ES weights,
    the six methods) for a quick study from Python or a test.
    """
    fractions = list(fractions or scoring.FRACTIONS)
    cfg = dict(cma or {})
    cfg.setdefault("fractions", fractions)
    cfg = weights_mod.CMAConfig.from_dict(cfg)
    folds = folds_mod.make_folds(ds, n_folds, seed)
    tables = []
    for fold in range(n_folds):
        train = scoring.training_ids(folds, fold)
        rid, _ = scoring.choose_reference(ds, train, reference)
        ref = ds[rid]
        recs = [ds[r] for r in train]
        pairs = [(r.rotations, ref.rotations, r.segments, ref.segments)
                 for r in recs if r.id != rid]
        w = {"variance": weights_mod.variance_weights(recs),
             "cma": weights_mod.optimise_weights(pairs, cfg, path_weighting=True,
                                                 progress=lambda m: None).weights}
        tables.append(scoring.score_fold(ds, folds, fold, rid, w, fractions=fractions,
                                 diagonal_weight=diagonal_weight))
    scores = pd.concat(tables, ignore_index=True)
    return scores, scoring.aggregate(scores)


def compare_runs(run_a, run_b, actions: Sequence[str], labels: Sequence[str] = ("a", "b"),
                 out=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Two finished runs of the same protocol side by side (e.g. two reference choices):
    per action and method the quality in each (mean over recordings, then over fractions),
    and the paired
    Wilcoxon test per recording (`scoring.paired_tests`, run b minus run a); and per fold
    the length of each run's reference against the training median. Written to
    `out`/comparison.csv and `out`/references.csv when `out` is given."""
    a_lab, b_lab = labels
    rows, refs = [], []
    for action in actions:
        sa, sb = (pd.read_csv(Results(r).scores(action)) for r in (run_a, run_b))
        both = pd.concat([sa.assign(method=sa.method + f" ({a_lab})"),
                          sb.assign(method=sb.method + f" ({b_lab})")], ignore_index=True)
        methods = [m for m in sa.method.unique() if m in set(sb.method)]
        tests = scoring.paired_tests(both, [(f"{m} ({b_lab})", f"{m} ({a_lab})") for m in methods])
        for m, t in zip(methods, tests.itertuples(), strict=True):
            rows.append({"action": action, "method": m,
                         f"quality_{a_lab}": sa[sa.method == m].groupby("fraction").quality
                         .mean().mean(),
                         f"quality_{b_lab}": sb[sb.method == m].groupby("fraction").quality
                         .mean().mean(),
                         "paired_diff": t.mean_diff, "p_value": t.p_value,
                         "rank_biserial": t.rank_biserial, "n": t.n})
        ds = load(Results(run_a).dataset(action))
        lengths = {r.id: r.n_frames for r in ds}
        folds = read_folds(Results(run_a).folds(action), ds)
        for k in sorted(folds.fold.unique()):
            ra, rb = (read_reference(Results(r).reference(action, k), ds)
                      for r in (run_a, run_b))
            train = folds[folds.fold != k].recording
            refs.append({"action": action, "fold": int(k), f"reference_{a_lab}": ra,
                         f"frames_{a_lab}": lengths[ra], f"reference_{b_lab}": rb,
                         f"frames_{b_lab}": lengths[rb],
                         "training_median_frames": float(np.median([lengths[r] for r in
                                                                    train]))})
    comparison, references = pd.DataFrame(rows), pd.DataFrame(refs)
    if out is not None:
        atomic_write_csv(Path(out) / "comparison.csv", comparison)
        atomic_write_csv(Path(out) / "references.csv", references)
    return comparison, references
