"""The evaluation protocol: fold reference, the six methods, scores and their aggregate."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..data.recording import Dataset
from ..dtw.alignment import Band, align
from ..dtw.batch import BatchEvaluator
from ..dtw.references import k_medoids
from .folds import fold_checked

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
    features: str = "pose"  #: "pose" (the joints), "turning" or "pca" (`wooedtw.data.features`)
    band: bool = False  #: restricted to the online band (`wooedtw.Band`)
    references: int = 1  #: k > 1: the fold's k-medoids, the best fitting one per prefix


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

#: The paper's future work as methods (issue 14): derivative features (each joint's
#: turning), the online band, several references, a PCA pose; each on the best method so
#: far (`oe-cma`) and on WOOE-DTW, and the promising combinations.
EXTENSIONS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("oe-cma-turning", "plain", "cma-turning-plain", features="turning"),
        Method("wooe-turning", "plw", "cma-turning-plw", features="turning"),
        Method("oe-cma-band", "plain", "cma-plain", band=True),
        Method("wooe-band", "plw", "cma-plw", band=True),
        Method("oe-cma-k3", "plain", "cma-plain", references=3),
        Method("oe-cma-k5", "plain", "cma-plain", references=5),
        Method("wooe-k3", "plw", "cma-plw", references=3),
        Method("wooe-k5", "plw", "cma-plw", references=5),
        Method("oe-pca", "plain", "uniform", features="pca"),
        Method("oe-cma-turning-k3", "plain", "cma-turning-plain", features="turning",
               references=3),
        Method("wooe-turning-k3", "plw", "cma-turning-plw", features="turning",
               references=3),
        Method("wooe-turning-band", "plw", "cma-turning-plw", features="turning",
               band=True),
    )
}
#: CMA-ES runs the extensions need: (features, recursion). CMA-ES weights for the PCA
#: components (`cma_weights(..., features="pca")`) are left out: measured once (docs/
#: extensions.md), they did not rescue the PCA pose, and their runs would take the grid
#: past twice the ablation's time.
EXTENSION_CMA = (("turning", "plain"), ("turning", "plw"))
#: every method by name: the grid, then the extensions
ALL_METHODS: dict[str, Method] = {**GRID, **EXTENSIONS}


def training_ids(folds: pd.DataFrame, fold: int) -> list[str]:
    fold = fold_checked(folds, fold)
    ids = folds.loc[folds["fold"] != fold, "recording"].tolist()
    if not ids:
        raise ValueError(f"fold {fold}: no training recordings")
    return ids


def test_ids(folds: pd.DataFrame, fold: int) -> list[str]:
    fold = fold_checked(folds, fold)
    ids = folds.loc[folds["fold"] == fold, "recording"].tolist()
    if not ids:
        raise ValueError(f"fold {fold}: no test recordings")
    return ids


#: the reference choices computed from the training recordings (see `choose_reference`)
MEDOIDS = ("medoid", "medoid-normalised")


def choose_reference(ds: Dataset, candidates: Sequence[str], choice: str = "medoid",
                     progress: Callable[[str], None] | None = None,
                     cost: np.ndarray | None = None) -> tuple[str, float]:
    """The fold's reference recording.

    ``"medoid"``: the candidate with the smallest summed offline-DTW cost (uniform weights)
    to the other candidates. A summed cost grows with the path, so this favours short
    recordings; ``"medoid-normalised"`` sums each pair's cost divided by its path length
    (the mean local cost along the path) instead. Any other value is taken as an explicit
    recording id, which must be among the candidates (the training part of the fold).

    `cost` is the candidates' `pairwise_costs` matrix of that choice if already computed.
    Returns ``(recording id, summed cost)`` (the cost is NaN for an explicit choice).
    """
    if choice not in MEDOIDS:
        if choice not in candidates:
            raise ValueError(f"reference: {choice!r} is not a training recording of the fold")
        return choice, float("nan")
    if cost is None:
        cost = pairwise_costs(ds, candidates, choice == "medoid-normalised", progress)
    total = cost.sum(axis=1)
    best = int(np.argmin(total))
    return candidates[best], float(total[best])


def pairwise_costs(ds: Dataset, ids: Sequence[str], normalised: bool = False,
                   progress: Callable[[str], None] | None = None) -> np.ndarray:
    """Offline-DTW cost (uniform weights) between every two recordings of `ids`, (n, n);
    divided by the path length with `normalised`."""
    recs = [ds[c] for c in ids]
    n = len(recs)
    cost = np.zeros((n, n))
    for a in range(n):
        for b in range(a + 1, n):
            # symmetric steps: the DTW cost does not depend on which one is the query
            al = align(recs[a].rotations, recs[b].rotations, open_end=False)
            cost[a, b] = cost[b, a] = al.cost / len(al.path) if normalised else al.cost
        if progress is not None and (a + 1) % 10 == 0:
            progress(f"reference: {a + 1}/{n} recordings")
    return cost


def choose_references(ds: Dataset, candidates: Sequence[str], ks: Sequence[int],
                      progress: Callable[[str], None] | None = None,
                      cost: np.ndarray | None = None) -> dict[int, list[str]]:
    """k references per k in `ks`: the k-medoids (`references.k_medoids`) of the
    candidates by `cost` (their `pairwise_costs` matrix; by default the summed offline-DTW
    cost of `choose_reference`'s ``"medoid"``, and k = 1 is that medoid)."""
    if cost is None:
        cost = pairwise_costs(ds, candidates, False, progress)
    return {int(k): [candidates[i] for i in k_medoids(cost, int(k))] for k in ks}


def _true_end(ref_truth, q_truth, last):
    return int(np.argmin(np.abs(ref_truth - q_truth[last])))


def score_fold(ds: Dataset, folds: pd.DataFrame, fold: int, reference: str,
               weights: Mapping[str, np.ndarray], *, fractions: Sequence[float] = FRACTIONS,
               diagonal_weight: float = 2.0, methods: Sequence[str] | None = None,
               variants: Mapping[str, Dataset] | None = None,
               references: Mapping[int, Sequence[str]] | None = None,
               band: Mapping | None = None) -> pd.DataFrame:
    """Quality of every method on the fold's test recordings at every fraction.

    Parameters
    ----------
    weights : mapping
        Joint weights by kind, ``{"variance": ..., "cma": ...}`` (uniform is implied;
        "cma" are the paper's, optimised for path weighting; the grid's other CMA-ES weights
        are "cma-plain", "cma-diagonal", "cma-sym2"; the extensions' "cma-turning-plain",
        "cma-turning-plw", of the variant's joints).
    methods : sequence of str, optional
        Names from `METHODS` (default, the paper's six), `GRID` or `EXTENSIONS`.
    variants : mapping, optional
        The data set in another representation, by `Method.features` ("turning", "pca";
        the same recordings).
    references : mapping, optional
        k -> the fold's k reference ids (`choose_references`), for methods with k > 1.
    band : mapping, optional
        ``Band`` settings (``speed``, ``width``) of the band methods; its typical length
        is the median length of the fold's training recordings.

    Returns
    -------
    DataFrame with one row per (method, fold, recording, fraction): ``quality``, ``end``
    (reference frame matched to the last observed frame), ``reference_length`` and, for
    data with a known time warp, ``end_error`` (frames, estimate minus truth). With
    several references these are of the reference that fits the prefix best
    (`MultiReferenceAligner`'s choice).
    """
    names = list(methods or METHODS)
    unknown = [m for m in names if m not in ALL_METHODS]
    if unknown:
        raise ValueError(f"methods: unknown {unknown} (known: {list(ALL_METHODS)})")
    data = {"pose": ds, **dict(variants or {})}
    tests = test_ids(folds, fold)
    typical = float(np.median([ds[r].n_frames for r in training_ids(folds, fold)]))
    kinds = {n: np.asarray(w, float) for n, w in weights.items()}
    if "cma" in kinds and "cma-plw" not in kinds:
        kinds["cma-plw"] = kinds["cma"]  # the paper's CMA-ES weights are for path weighting
    rows = []
    for name in names:
        m = ALL_METHODS[name]
        if m.features not in data:
            raise ValueError(f"features: method {name} needs the {m.features!r} data set")
        view = data[m.features]
        w = np.ones(len(view.joint_names)) if m.weights == "uniform" else kinds.get(m.weights)
        if w is None:
            raise ValueError(f"weights: method {name} needs {m.weights!r} weights")
        if m.references == 1:
            ref_ids = [reference]
        elif references is None or m.references not in references:
            raise ValueError(f"references: method {name} needs the fold's {m.references} "
                             "references")
        else:
            ref_ids = list(references[m.references])
        fr = [1.0] if m.complete_only else list(fractions)
        test_recs = [view[r] for r in tests]
        kw = recursion_kwargs(m.recursion, diagonal_weight)
        if m.band:
            kw["band"] = Band(typical, **dict(band or {}))
        results = []
        for rid in ref_ids:
            ref = view[rid]
            ev = BatchEvaluator([(r.rotations, ref.rotations, r.segments, ref.segments)
                                 for r in test_recs], fr, open_end=m.open_end,
                                dtype=np.float64, **kw)
            quality, ends, cost = ev.evaluate(w[None, :], costs=True)
            last = np.array([[ev.last_frame(p, f) for f in range(len(fr))]
                             for p in range(len(test_recs))])
            fit = cost[0] / (last + 1 + ends[0] + 1)  # as MultiReferenceAligner's fit
            results.append((ds[rid], quality[0], ends[0], fit, last))
        pick = np.argmin(np.stack([res[3] for res in results]), axis=0)
        for p, r in enumerate(test_recs):
            truth = ds[r.id].truth
            for f, frac in enumerate(fr):
                ref, quality, ends, _, last = results[pick[p, f]]
                row = {"method": name, "fold": fold, "recording": r.id, "fraction": frac,
                       "quality": quality[p, f], "end": int(ends[p, f]),
                       "reference_length": ref.n_frames}
                if truth is not None and ref.truth is not None:
                    row["end_error"] = int(ends[p, f]) - _true_end(ref.truth, truth,
                                                                   last[p, f])
                rows.append(row)
    return pd.DataFrame(rows)


#: The paper's methods whose joint weights come from the CMA-ES search (whose scores
#: depend on its seed); the others are the same for every seed.
SEEDED: tuple[str, ...] = tuple(m.name for m in METHODS.values() if m.weights == "cma-plw")


def _fold_mean_means(scores: pd.DataFrame) -> pd.Series:
    fold_means = scores.groupby(["method", "fraction", "fold"])["quality"].mean()
    return fold_means.groupby(["method", "fraction"]).mean()


def aggregate(scores: pd.DataFrame, seeds: Mapping[int, pd.DataFrame] | None = None
              ) -> pd.DataFrame:
    """Per (method, fraction): mean and std over folds of the fold means, the number of
    folds, the mean over all recordings, and the spread over CMA-ES seeds.

    `scores` are the first seed's (every method); `seeds` maps each further seed to the
    scores of the methods it moves (`SEEDED`). ``mean_seeds``, ``sd_seeds``,
    ``min_seeds`` and ``max_seeds`` are over the seeds' means (each the mean over folds
    of the fold means), ``n_seeds`` their number; a method without CMA-ES weights has the
    same mean for every seed (``sd_seeds`` 0), one with CMA-ES weights that no further
    seed scored has one seed's mean only (``n_seeds`` 1, ``sd_seeds`` NaN).
    """
    fold_means = scores.groupby(["method", "fraction", "fold"])["quality"].mean()
    agg = fold_means.groupby(["method", "fraction"]).agg(["mean", "std", "count"])
    agg = agg.rename(columns={"count": "n"}).reset_index()
    agg["mean_recordings"] = scores.groupby(["method", "fraction"])["quality"].mean().values
    per_seed = [agg.set_index(["method", "fraction"])["mean"]]
    for seed, table in (seeds or {}).items():
        moved = _fold_mean_means(table)
        extra = set(moved.index) - set(per_seed[0].index)
        if extra:
            raise ValueError(f"seed {seed}: scores of {sorted(extra)[0]} that the first seed "
                             f"has not")
        per_seed.append(moved.combine_first(per_seed[0]).loc[per_seed[0].index])
    wide = pd.concat(per_seed, axis=1).to_numpy()
    agg["mean_seeds"] = wide.mean(axis=1)
    agg["sd_seeds"] = wide.std(axis=1, ddof=1) if wide.shape[1] > 1 else 0.0
    agg["min_seeds"], agg["max_seeds"] = wide.min(axis=1), wide.max(axis=1)
    agg["n_seeds"] = wide.shape[1]
    # a method with CMA-ES weights that no further seed scored has one seed's value only
    rerun = set().union(*(set(t["method"]) for t in (seeds or {}).values()))
    alone = agg["method"].map(lambda m: m in ALL_METHODS and m not in rerun
                              and ALL_METHODS[m].weights.startswith("cma"))
    agg.loc[alone, "sd_seeds"] = np.nan
    agg.loc[alone, "n_seeds"] = 1
    for col in ("mean_seeds", "min_seeds", "max_seeds"):
        agg.loc[alone, col] = agg.loc[alone, "mean"]
    order = {n: i for i, n in enumerate(ALL_METHODS)}
    agg = agg.sort_values(["method", "fraction"], key=lambda c: c.map(order) if c.name ==
                          "method" else c)
    return agg.reset_index(drop=True)


def seed_table(scores: pd.DataFrame, seeds: Mapping[int, pd.DataFrame] | None = None,
               first_seed: int = 1, baseline: str = "oe") -> pd.DataFrame:
    """Per CMA-ES seed and method it moves (`SEEDED`): the mean quality over the fractions,
    the fractions at which the method is the best online method (strictly above every
    other, the others as in `scores`), and the paired difference to `baseline` (mean over
    the recordings of each one's quality averaged over the fractions).

    `scores` are the first seed's (`first_seed`, every method), `seeds` the further seeds'
    scores of the methods they move.
    """
    online = scores[~scores["method"].isin([m.name for m in ALL_METHODS.values()
                                             if m.complete_only])]
    online_means = _fold_mean_means(online).unstack(0)  # fraction x method
    base = (scores[scores["method"] == baseline].groupby("recording")["quality"].mean()
            if baseline in set(scores["method"]) else None)
    rows = []
    for seed, table in {first_seed: scores, **dict(seeds or {})}.items():
        for method in [m for m in SEEDED if m in set(table["method"])]:
            own = table[table["method"] == method]
            means = _fold_mean_means(own).loc[method]
            others = online_means.drop(columns=method, errors="ignore").reindex(means.index)
            best = int((means.to_numpy()[:, None] > others.to_numpy()).all(axis=1).sum())
            row = {"seed": seed, "method": method, "mean over fractions": means.mean(),
                   "best online at fractions": best, "fractions": len(means)}
            if base is not None:
                diff = (own.groupby("recording")["quality"].mean() - base).dropna()
                row[f"paired difference to {baseline}"] = diff.mean()
            rows.append(row)
    return pd.DataFrame(rows)


def paired_tests(scores: pd.DataFrame, comparisons: Sequence[tuple[str, str]] | None = None,
                 ) -> pd.DataFrame:
    """Paired Wilcoxon signed-rank tests between methods, per test recording.

    Each recording contributes its quality averaged over the fractions (for comparisons
    with ``dtw``, which sees the complete input only: its quality at fraction 1.0 against
    the other method's at 1.0). Default comparisons: every method against ``oe``,
    ``wooe`` against ``oe-plw-variance``, and every extension against ``oe-cma`` and
    ``wooe``.

    Returns one row per comparison: ``n`` recordings, mean and median difference
    (method minus baseline), the Wilcoxon statistic and two-sided p value (scipy), and the
    matched-pairs rank-biserial correlation (+1: the method is better on every
    recording, -1: worse on every one).
    """
    from scipy.stats import rankdata, wilcoxon

    present = [m for m in ALL_METHODS if m in set(scores["method"])]
    if comparisons is None:
        comparisons = [(m, "oe") for m in present if m != "oe"]
        if "wooe" in present and "oe-plw-variance" in present:
            comparisons.append(("wooe", "oe-plw-variance"))
        # every extension against the best method so far and against WOOE-DTW
        comparisons += [(m, base) for m in present if m in EXTENSIONS
                        for base in ("oe-cma", "wooe") if base in present]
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
