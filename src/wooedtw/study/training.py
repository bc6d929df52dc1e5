"""What each fold of a study trains: the subject-grouped folds, the fold's reference and
its joint weights (variance, CMA-ES), as files: what the ``folds``, ``reference`` and
``weights`` rules and commands call.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .._messages import say, say_progress
from ..data import features as data_features
from ..data.files import atomic_write_csv, atomic_write_text
from ..data.recording import load
from ..fitting import weights as weights_mod
from . import folds as folds_mod
from . import scoring
from .layout import read_folds, read_reference


def write_json(path, doc: dict) -> None:
    atomic_write_text(path, json.dumps(doc, indent=2) + "\n")


def make_folds(dataset, out, n_folds: int = 5, seed: int = 1) -> pd.DataFrame:
    table = folds_mod.make_folds(load(dataset), n_folds, seed)
    atomic_write_csv(out, table)
    return table


def choose_reference(dataset, folds, fold: int, out, choice: str = "medoid",
                     ks: Sequence[int] = (3, 5)) -> str:
    """The fold's reference (`scoring.choose_reference`) and, from the same cost matrix,
    its k references for every k in `ks` (k-medoids, `scoring.choose_references`; none for
    an explicit reference id), into one JSON file."""
    ds = load(dataset)
    ids = scoring.training_ids(read_folds(folds, ds), fold)
    cost = (scoring.pairwise_costs(ds, ids, choice == "medoid-normalised", say)
            if choice in scoring.MEDOIDS else None)
    rid, total = scoring.choose_reference(ds, ids, choice, say, cost)
    refs = {} if cost is None else scoring.choose_references(
        ds, ids, [k for k in ks if k <= len(ids)], cost=cost)
    write_json(out, {"fold": fold, "reference": rid, "choice": choice,
                     "summed_dtw_cost": None if np.isnan(total) else total,
                     "references": {str(k): v for k, v in refs.items()}})
    return rid


def variance_weights(dataset, folds, fold: int, out) -> np.ndarray:
    ds = load(dataset)
    train = [ds[r] for r in scoring.training_ids(read_folds(folds, ds), fold)]
    w = weights_mod.variance_weights(train)
    write_json(out, {"fold": fold, "method": "variance", "joint_names": list(ds.joint_names),
                     "weights": w.tolist()})
    return w


def cma_weights(dataset, folds, fold: int, reference, out, history=None,
                settings: Mapping | None = None, recursion: str = "plw",
                diagonal_weight: float = 2.0, features: str | None = None,
                feature_settings: Mapping | None = None) -> np.ndarray:
    """CMA-ES weights of a fold, optimised for `recursion` (the paper: "plw"); with
    `features` ("turning", "pca") for that representation of the data
    (`features.represent`, fit on the fold's training recordings)."""
    ds = load(dataset)
    train_ids = scoring.training_ids(read_folds(folds, ds), fold)
    if features:
        ds = data_features.represent(ds, features, feature_settings, train_ids)
    train = [ds[r] for r in train_ids]
    ref = ds[read_reference(reference, ds)]
    cfg = weights_mod.CMAConfig.from_dict(dict(settings or {}))
    pairs = [(r.rotations, ref.rotations, r.segments, ref.segments)
             for r in train if r.id != ref.id]
    res = weights_mod.optimise_weights(
        pairs, cfg, progress=lambda m: say_progress(f"fold {fold} {m}"),
        **scoring.recursion_kwargs(recursion, diagonal_weight))
    if history is not None:
        atomic_write_csv(history, pd.DataFrame(res.history).assign(fold=fold))
    write_json(out, {"fold": fold, "method": "cma", "joint_names": list(ds.joint_names),
                     "weights": res.weights.tolist(), "fitness": res.fitness,
                     "initial_fitness": res.initial_fitness, "reference": ref.id,
                     "recursion": recursion, "features": features or "pose",
                     "settings": cfg.as_dict()})
    return res.weights
