"""What is measured of each fold, as files: every method's quality on the fold's test
recordings (`score`), the summary over folds with its paired tests and headline
(`aggregate`), and the per-frame times (`latency`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd

from ..data import features as data_features
from ..data.files import atomic_write_csv, read_csv
from ..data.recording import load
from . import headline, scoring, timing
from .layout import read_folds, read_json, read_reference, read_weights


def score(dataset, folds, fold: int, reference, variance, cma, out,
          fractions: Sequence[float] | None = None, diagonal_weight: float = 2.0,
          methods: Sequence[str] | None = None, cma_variants: Mapping | None = None,
          extensions: Mapping | None = None, grid_out=None) -> pd.DataFrame:
    """Score a fold; `cma_variants` maps a recursion ("plain", ...) or a representation
    and recursion ("turning-plain", ...) to its CMA-ES weights file, for the ablation
    grid and the extensions (`methods` then names their methods; the several-reference
    ones read the fold's k-medoids from the reference file), `extensions` the config's
    settings of the representations (``turning``, ``pca``) and of the ``band``. With
    `grid_out`, every method's rows go there and `out` keeps the paper's six, so that a
    grid run leaves the protocol's tables as the protocol makes them."""
    ds = load(dataset)
    table = read_folds(folds, ds)
    ext = dict(extensions or {})
    wanted = ({scoring.ALL_METHODS[m].features for m in methods or ()}
              & set(data_features.REPRESENTATIONS))
    train = scoring.training_ids(table, fold)
    variants = {k: data_features.represent(ds, k, ext.get(k), train) for k in wanted}
    weights = {"variance": read_weights(variance, ds).values, "cma": read_weights(cma, ds).values}
    for variant, path in (cma_variants or {}).items():
        kind = variant.split("-")[0]
        weights[f"cma-{variant}"] = read_weights(path, variants.get(kind, ds)).values
    ref_doc = read_json(reference, "reference")
    refs = {int(k): v for k, v in (ref_doc.get("references") or {}).items()}
    table = scoring.score_fold(ds, table, fold, read_reference(reference, ds),
                       weights, fractions=fractions or scoring.FRACTIONS,
                       diagonal_weight=diagonal_weight, methods=methods, variants=variants,
                       references=refs or None, band=ext.get("band"))
    if grid_out is not None:  # the grid's own table; the protocol's keeps its six methods
        atomic_write_csv(grid_out, table)
        table = table[table.method.isin(scoring.METHODS)].reset_index(drop=True)
    atomic_write_csv(out, table)
    return table


def _score_tables(scores: Sequence) -> pd.DataFrame:
    frames = []
    for p in scores:
        t = read_csv(p, "score table")
        lacking = [c for c in ("method", "fraction", "fold", "quality") if c not in t.columns]
        if lacking:
            raise ValueError(f"{p}: not a score table of 'wooedtw score' (no column "
                             f"{lacking[0]!r})")
        if not all(pd.api.types.is_numeric_dtype(t[c]) for c in ("fraction", "quality")):
            raise ValueError(f"{p}: columns fraction and quality must hold numbers")
        frames.append(t)
    allscores = pd.concat(frames, ignore_index=True)
    if allscores.empty:
        raise ValueError(f"{scores[0]}: no scores (an empty table)")
    return allscores


def aggregate(scores: Sequence, out, combined=None, paired=None,
              headline_csv=None, seed_scores: Mapping[int, Sequence] | None = None,
              seeds_csv=None, first_seed: int = 1) -> pd.DataFrame:
    """Summary over folds into `out`; optionally all scores in one table (`combined`), the
    paired Wilcoxon tests per recording (`paired`), the headline table (methods ranked,
    `headline_csv`) and, with the score tables of further CMA-ES seeds (`seed_scores`:
    seed -> one table per fold), the spread over seeds (`seeds_csv`: per seed, see
    `scoring.seed_table`; `first_seed` is the seed of `scores`)."""
    allscores = _score_tables(scores)
    seeds = {int(k): _score_tables(v) for k, v in (seed_scores or {}).items()}
    table = scoring.aggregate(allscores, seeds)
    if combined is not None:
        atomic_write_csv(combined, allscores)
    if paired is not None:
        atomic_write_csv(paired, scoring.paired_tests(allscores))
    if headline_csv is not None:
        atomic_write_csv(headline_csv, headline.study_headline(table))
    if seeds_csv is not None:
        atomic_write_csv(seeds_csv, scoring.seed_table(allscores, seeds, first_seed))
    atomic_write_csv(out, table)
    return table


def latency(dataset, folds, fold: int, reference, out, weights=None, repeats: int = 3,
            reference_lengths: Sequence[int] = (100, 200, 400, 600, 800, 1000)) -> pd.DataFrame:
    ds = load(dataset)
    table_f = read_folds(folds, ds)
    ref = ds[read_reference(reference, ds)]
    w = read_weights(weights, ds).values if weights else None
    queries = [ds[r].rotations for r in scoring.test_ids(table_f, fold)]
    table = timing.measure(ref.rotations, queries, w, repeats=repeats,
                    reference_lengths=reference_lengths).assign(fold=fold)
    atomic_write_csv(out, table)
    return table
