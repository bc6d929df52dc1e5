"""The evaluation protocol: fold reference, the six methods, scores and their aggregate."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .alignment import align
from .batch import BatchEvaluator
from .recording import Dataset

#: The fractions of the input observed at which every method is scored.
FRACTIONS: tuple[float, ...] = tuple(np.round(np.arange(1, 21) / 20, 2))


#: The recursions of the comparison: keyword arguments of `BatchEvaluator` (and of
#: `weights.optimise_weights`). "diagonal" takes the configured penalty; "sym2" is
#: dtw-python's symmetric2 (diagonal weight 2) with its open end, D / (n + j).
RECURSIONS: dict[str, dict] = {
    "plain": {"path_weighting": False, "end": "raw"},
    "diagonal": {"path_weighting": False, "end": "raw"},
    "plw": {"path_weighting": True, "end": "ratio"},
    "sym2": {"path_weighting": False, "diagonal_weight": 2.0, "end": "n+m"},
    # path-length weighted recursion, open end chosen by D / (n + j) instead of D / L
    "plw-nm": {"path_weighting": True, "end": "n+m"},
}


def recursion_kwargs(recursion: str, diagonal_weight: float = 2.0) -> dict:
    """`BatchEvaluator` keyword arguments of a recursion."""
    if recursion not in RECURSIONS:
        raise ValueError(f"recursion: unknown {recursion!r} (known: {list(RECURSIONS)})")
    kw = dict(RECURSIONS[recursion])
    if recursion == "diagonal":
        kw["diagonal_weight"] = diagonal_weight
    return kw


@dataclass(frozen=True)
class Method:
    """One aligner of the comparison."""

    name: str
    recursion: str  #: a key of RECURSIONS
    weights: str  #: "uniform", "variance", or "cma-<recursion>" (CMA-ES for that recursion)
    open_end: bool = True
    complete_only: bool = False  #: scored on the complete input only (offline DTW)


#: The paper's six methods, with the names every output uses.
METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("dtw", "plain", "uniform", open_end=False, complete_only=True),
        Method("oe", "plain", "uniform"),
        Method("oe-diagonal", "diagonal", "uniform"),
        Method("oe-plw", "plw", "uniform"),
        Method("oe-plw-variance", "plw", "variance"),
        Method("wooe", "plw", "cma-plw"),
    )
}

#: The ablation grid: weights {uniform, variance, CMA-ES optimised for the recursion} x
#: recursion {plain, diagonal penalty, path-length weighting, symmetric2}, plus WOOE-DTW
#: with the open end chosen by D / (n + j) (a remedy for the long-detour weakness of D / L).
GRID: dict[str, Method] = {
    **METHODS,
    **{m.name: m for m in (
        Method("oe-variance", "plain", "variance"),
        Method("oe-cma", "plain", "cma-plain"),
        Method("oe-diagonal-variance", "diagonal", "variance"),
        Method("oe-diagonal-cma", "diagonal", "cma-diagonal"),
        Method("sym2", "sym2", "uniform"),
        Method("sym2-variance", "sym2", "variance"),
        Method("sym2-cma", "sym2", "cma-sym2"),
        Method("wooe-nm", "plw-nm", "cma-plw"),
    )},
}
#: The recursions whose CMA-ES weights the grid needs besides the paper's ("plw").
GRID_CMA = ("plain", "diagonal", "sym2")


def training_ids(folds: pd.DataFrame, fold: int) -> list[str]:
    ids = folds.loc[folds["fold"] != fold, "recording"].tolist()
    if not ids:
        raise ValueError(f"fold {fold}: no training recordings")
    return ids


def test_ids(folds: pd.DataFrame, fold: int) -> list[str]:
    ids = folds.loc[folds["fold"] == fold, "recording"].tolist()
    if not ids:
        raise ValueError(f"fold {fold}: no test recordings (folds: "
                         f"{sorted(folds['fold'].unique())})")
    return ids


#: the reference choices computed from the training recordings (see `choose_reference`)
MEDOIDS = ("medoid", "medoid-normalised")


def choose_reference(ds: Dataset, candidates: Sequence[str], choice: str = "medoid",
                     progress: Callable[[str], None] | None = None) -> tuple[str, float]:
    """The fold's reference recording.

    ``"medoid"``: the candidate with the smallest summed offline-DTW cost (uniform weights)
    to the other candidates. A summed cost grows with the path, so this favours short
    recordings; ``"medoid-normalised"`` sums each pair's cost divided by its path length
    (the mean local cost along the path) instead. Any other value is taken as an explicit
    recording id, which must be among the candidates (the training part of the fold).

    Returns ``(recording id, summed cost)`` (the cost is NaN for an explicit choice).
    """
    if choice not in MEDOIDS:
        if choice not in candidates:
            raise ValueError(f"reference: {choice!r} is not a training recording of the fold")
        return choice, float("nan")
    recs = [ds[c] for c in candidates]
    n = len(recs)
    cost = np.zeros((n, n))
    for a in range(n):
        for b in range(a + 1, n):
            # symmetric steps: the DTW cost does not depend on which one is the query
            al = align(recs[a].rotations, recs[b].rotations, open_end=False)
            cost[a, b] = cost[b, a] = (al.cost if choice == "medoid" else
                                       al.cost / len(al.path))
        if progress is not None and (a + 1) % 10 == 0:
            progress(f"reference: {a + 1}/{n} recordings")
    total = cost.sum(axis=1)
    best = int(np.argmin(total))
    return recs[best].id, float(total[best])


def _true_end(ref_truth, q_truth, last):
    return int(np.argmin(np.abs(ref_truth - q_truth[last])))


def score_fold(ds: Dataset, folds: pd.DataFrame, fold: int, reference: str,
               weights: Mapping[str, np.ndarray], *, fractions: Sequence[float] = FRACTIONS,
               diagonal_weight: float = 2.0, methods: Sequence[str] | None = None,
               ) -> pd.DataFrame:
    """Quality of every method on the fold's test recordings at every fraction.

    Parameters
    ----------
    weights : mapping
        Joint weights by kind, ``{"variance": ..., "cma": ...}`` (uniform is implied;
        "cma" are the paper's, optimised for path weighting; the grid's other CMA-ES weights
        are "cma-plain", "cma-diagonal", "cma-sym2").
    methods : sequence of str, optional
        Names from `METHODS` (default, the paper's six) or `GRID`.

    Returns
    -------
    DataFrame with one row per (method, fold, recording, fraction): ``quality``, ``end``
    (reference frame matched to the last observed frame) and, for data with a known time
    warp, ``end_error`` (frames, estimate minus truth).
    """
    names = list(methods or METHODS)
    unknown = [m for m in names if m not in GRID]
    if unknown:
        raise ValueError(f"methods: unknown {unknown} (known: {list(GRID)})")
    ref = ds[reference]
    tests = [ds[r] for r in test_ids(folds, fold)]
    k = len(ds.joint_names)
    kinds = {"uniform": np.ones(k), **{n: np.asarray(w, float) for n, w in weights.items()}}
    if "cma" in kinds and "cma-plw" not in kinds:
        kinds["cma-plw"] = kinds["cma"]  # the paper's CMA-ES weights are for path weighting
    rows = []
    for name in names:
        m = GRID[name]
        if m.weights not in kinds:
            raise ValueError(f"weights: method {name} needs {m.weights!r} weights")
        fr = [1.0] if m.complete_only else list(fractions)
        ev = BatchEvaluator([(r.rotations, ref.rotations, r.segments, ref.segments)
                             for r in tests], fr, open_end=m.open_end, dtype=np.float64,
                            **recursion_kwargs(m.recursion, diagonal_weight))
        quality, ends = ev.evaluate(kinds[m.weights][None, :])
        for p, r in enumerate(tests):
            for f, frac in enumerate(fr):
                last = ev.last_frame(p, f)
                row = {"method": name, "fold": fold, "recording": r.id, "fraction": frac,
                       "quality": quality[0, p, f], "end": int(ends[0, p, f]),
                       "reference_frames": ref.n_frames}
                if r.truth is not None and ref.truth is not None:
                    row["end_error"] = int(ends[0, p, f]) - _true_end(ref.truth, r.truth,
                                                                      last)
                rows.append(row)
    return pd.DataFrame(rows)


def aggregate(scores: pd.DataFrame) -> pd.DataFrame:
    """Per (method, fraction): mean and std over folds of the fold means, the number of
    folds, and the mean over all recordings."""
    fold_means = scores.groupby(["method", "fraction", "fold"])["quality"].mean()
    agg = fold_means.groupby(["method", "fraction"]).agg(["mean", "std", "count"])
    agg = agg.rename(columns={"count": "n"}).reset_index()
    agg["mean_recordings"] = scores.groupby(["method", "fraction"])["quality"].mean().values
    order = {n: i for i, n in enumerate(GRID)}
    agg = agg.sort_values(["method", "fraction"], key=lambda c: c.map(order) if c.name ==
                          "method" else c)
    return agg.reset_index(drop=True)


def paired_tests(scores: pd.DataFrame, comparisons: Sequence[tuple[str, str]] | None = None,
                 ) -> pd.DataFrame:
    """Paired Wilcoxon signed-rank tests between methods, per test recording.

    Each recording contributes its quality averaged over the fractions (for comparisons
    with ``dtw``, which sees the complete input only: its quality at fraction 1.0 against
    the other method's at 1.0). Default comparisons: every method against ``oe``, and
    ``wooe`` against ``oe-plw-variance``.

    Returns one row per comparison: ``n`` recordings, mean and median difference
    (method minus baseline), the Wilcoxon statistic and two-sided p value (scipy), and the
    matched-pairs rank-biserial correlation (+1: the method is better on every
    recording, -1: worse on every one).
    """
    from scipy.stats import rankdata, wilcoxon

    present = [m for m in GRID if m in set(scores["method"])]
    if comparisons is None:
        comparisons = [(m, "oe") for m in present if m != "oe"]
        if "wooe" in present and "oe-plw-variance" in present:
            comparisons.append(("wooe", "oe-plw-variance"))
    mean_q = scores.groupby(["method", "recording"])["quality"].mean().unstack(0)
    full_q = scores[np.isclose(scores["fraction"], 1.0)].pivot_table(
        index="recording", columns="method", values="quality")
    rows = []
    for method, base in comparisons:
        table = full_q if "dtw" in (method, base) else mean_q
        if method not in table or base not in table:
            raise ValueError(f"paired_tests: no scores of {method!r} or {base!r}")
        pair = table[[method, base]].dropna()
        diff = (pair[method] - pair[base]).to_numpy()
        nonzero = diff[diff != 0]
        if nonzero.size:
            ranks = rankdata(np.abs(nonzero))
            rbc = (ranks[nonzero > 0].sum() - ranks[nonzero < 0].sum()) / ranks.sum()
            stat, p = wilcoxon(diff, zero_method="wilcox")
        else:
            rbc, stat, p = 0.0, float("nan"), 1.0
        rows.append({"method": method, "baseline": base,
                     "fractions": "1.0" if table is full_q else "mean over fractions",
                     "n": len(diff), "mean_diff": float(diff.mean()),
                     "median_diff": float(np.median(diff)), "wilcoxon_W": float(stat),
                     "p_value": float(p), "rank_biserial": float(rbc)})
    return pd.DataFrame(rows)
