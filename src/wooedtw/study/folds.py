"""Subject-grouped k-fold splits: no subject in both the training and test part of a fold."""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.model_selection import GroupKFold

from ..data.recording import Dataset


def make_folds(ds: Dataset, n_folds: int = 5, seed: int = 1) -> pd.DataFrame:
    """Assign each recording's subject to one test fold.

    Subjects are shuffled with `seed`, then split by scikit-learn's `GroupKFold`, which
    balances the number of recordings per fold; the same data set, folds and seed give the
    same table.

    Returns
    -------
    DataFrame with columns ``recording, subject, fold`` (fold in 0 .. n_folds-1): the fold
    in which the recording is a test recording.
    """
    n_subjects = len(ds.subjects)
    if n_folds < 2:
        raise ValueError(f"folds: need at least 2 folds, got {n_folds}")
    if n_subjects < n_folds:
        raise ValueError(f"folds: {n_subjects} subjects cannot fill {n_folds} folds")
    rng = np.random.default_rng(seed)
    order = {s: i for i, s in enumerate(rng.permutation(ds.subjects))}
    recs = sorted(ds.recordings, key=lambda r: (order[r.subject], r.id))
    groups = [order[r.subject] for r in recs]
    fold = np.empty(len(recs), dtype=int)
    for k, (_, test) in enumerate(GroupKFold(n_splits=n_folds).split(recs, groups=groups)):
        fold[test] = k
    table = pd.DataFrame({"recording": [r.id for r in recs],
                          "subject": [r.subject for r in recs], "fold": fold})
    return table.sort_values(["fold", "recording"]).reset_index(drop=True)


def check_folds(table: pd.DataFrame, ds: Dataset, where: str = "folds") -> None:
    """ValueError unless `table` assigns every recording of `ds` to one fold and keeps each
    subject in a single fold."""
    need = {"recording", "subject", "fold"}
    if not need <= set(table.columns):
        raise ValueError(f"{where}: needs columns {sorted(need)}")
    ids = {r.id for r in ds.recordings}
    if set(table["recording"]) != ids or len(table) != len(ids):
        raise ValueError(f"{where}: recordings do not match the data set")
    per_subject = table.groupby("subject")["fold"].nunique()
    if (per_subject > 1).any():
        raise ValueError(f"{where}: subject {per_subject.idxmax()} is in several folds")


def fold_checked(table: pd.DataFrame, fold: int, where: str = "--fold") -> int:
    """`fold` if it is one of the folds table's folds; ValueError naming `where` and the
    folds there are."""
    folds = sorted(int(f) for f in set(table.fold))
    if isinstance(fold, bool) or not isinstance(fold, int | np.integer) or int(fold) not in folds:
        raise ValueError(f"{where}: {fold!r} is not a fold (folds {', '.join(map(str, folds))})")
    return int(fold)
