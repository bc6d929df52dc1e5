"""Inputs at another tempo: a recording resampled in time, and how the online band and
the unbanded methods score on such inputs (what a band costs when a person moves much
faster or slower than the reference)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.spatial.transform import Slerp

from .._messages import say
from ..data.files import atomic_write_csv
from ..data.recording import Dataset, Recording, load
from ..data.rotations import from_wxyz, to_wxyz
from .layout import read_folds, read_reference, read_weights
from .scoring import FRACTIONS, score_fold, test_ids

#: tempo factors of the band study: 2 = twice as fast (half the frames)
FACTORS: tuple[float, ...] = (0.5, 0.67, 1.0, 1.5, 2.0)
#: the methods compared at every tempo: the two best online methods, with and without band
METHODS: tuple[str, ...] = ("oe-cma", "oe-cma-band", "wooe", "wooe-band")


def retime(rec: Recording, factor: float) -> Recording:
    """`rec` performed `factor` times as fast: ``round((T - 1) / factor) + 1`` frames at
    the same frame rate, rotations interpolated on the rotation group (slerp per joint),
    segment labels and unmeasured frames from the nearest frame, the true time warp
    (synthetic data) linearly."""
    if not factor > 0:
        raise ValueError(f"factor: must be > 0, got {factor!r}")
    n = rec.n_frames
    m = max(2, int(round((n - 1) / factor)) + 1)
    t = np.linspace(0.0, n - 1.0, m)
    frames = np.arange(n, dtype=float)
    q = np.empty((m,) + rec.rotations.shape[1:])
    for d in range(rec.rotations.shape[1]):
        q[:, d] = to_wxyz(Slerp(frames, from_wxyz(rec.rotations[:, d]))(t))
    near = np.rint(t).astype(int)
    return replace(
        rec, rotations=q, segments=np.asarray(rec.segments)[near],
        truth=None if rec.truth is None else np.interp(t, frames, rec.truth),
        signal=None if rec.signal is None else np.asarray(rec.signal)[near],
        missing=None if rec.missing is None else np.asarray(rec.missing)[near],
        source=f"{rec.source} x{factor:g} tempo")


def tempo_scores(ds: Dataset, folds: pd.DataFrame, fold: int, reference: str,
                 weights: Mapping[str, np.ndarray], band: Mapping | None = None,
                 factors: Sequence[float] = FACTORS, methods: Sequence[str] = METHODS,
                 fractions: Sequence[float] | None = None) -> pd.DataFrame:
    """`scoring.score_fold` of `methods` on the fold's test recordings retimed by every
    factor (the training recordings, the reference and the band's typical length stay as
    they are); a ``tempo`` column gives the factor."""
    tests = set(test_ids(folds, fold))
    out = []
    for f in factors:
        recs = tuple(retime(r, f) if r.id in tests else r for r in ds)
        table = score_fold(replace(ds, recordings=recs), folds, fold, reference, weights,
                           fractions=fractions or FRACTIONS, methods=list(methods),
                           band=band)
        out.append(table.assign(tempo=float(f)))
    return pd.concat(out, ignore_index=True)


def band_tempo(dataset, folds, references: Sequence, cma: Sequence, cma_plain: Sequence,
               out, png, figure_csv, band: Mapping | None = None,
               factors: Sequence[float] | None = None,
               fractions: Sequence[float] | None = None) -> pd.DataFrame:
    """The online band on inputs at other tempos (`tempo_scores`), every fold: the
    scores into `out`, the figure (quality by tempo, with and without band) into `png`
    with its numbers in `figure_csv`."""
    from . import plots as fig  # matplotlib: loaded when a figure is drawn

    ds = load(dataset)
    table = read_folds(folds, ds)
    parts = []
    for k, (ref, w, wp) in enumerate(zip(references, cma, cma_plain, strict=True)):
        say(f"band tempo: fold {k + 1}/{len(cma)}")
        weights = {"cma": read_weights(w, ds).values, "cma-plain": read_weights(wp, ds).values}
        parts.append(tempo_scores(ds, table, k, read_reference(ref, ds),
                                  weights, band, factors or FACTORS, fractions=fractions))
    scores = pd.concat(parts, ignore_index=True)
    atomic_write_csv(out, scores)
    fig.band_tempo(scores, png, figure_csv)
    return scores
