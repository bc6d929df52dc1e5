"""Per-frame latency of the online aligner: update and backtrace times, as in the paper."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..dtw.batch import prefix_length
from ..dtw.online import OnlineAligner


def _resample(reference: np.ndarray, frames: int) -> np.ndarray:
    idx = np.round(np.linspace(0, len(reference) - 1, frames)).astype(int)
    return reference[idx]


def measure(reference: np.ndarray, queries: Sequence[np.ndarray], weights=None, *,
            fractions: Sequence[float] = (0.2, 0.6, 1.0),
            reference_lengths: Sequence[int] = (100, 200, 400, 600, 800, 1000),
            repeats: int = 3, dtype=np.float64) -> pd.DataFrame:
    """Latency table (microseconds, medians over queries and repeats).

    Rows: ``update`` and ``backtrace`` at each fraction of the input observed (the update
    time of the frame at that point; the time of the full path there), and ``update`` for
    the reference resampled to each length in `reference_lengths` (median over all frames).
    """
    if not 1 <= int(repeats) <= 1000:
        raise ValueError(f"repeats: must be in [1, 1000], got {repeats}")
    rows = []
    al = OnlineAligner(reference, weights, path_weighting=True, dtype=dtype)
    for f in queries[0][:3]:  # compile outside the measurements
        al.push(f)
    al.path()
    upd = {f: [] for f in fractions}
    back = {f: [] for f in fractions}
    for _ in range(repeats):
        for q in queries:
            marks = {prefix_length(len(q), f) - 1: f for f in fractions}
            al.reset(len(q))
            for i, frame in enumerate(q):
                t0 = time.perf_counter()
                al.push(frame)
                dt = time.perf_counter() - t0
                if i in marks:
                    upd[marks[i]].append(dt)
                    t0 = time.perf_counter()
                    al.path()
                    back[marks[i]].append(time.perf_counter() - t0)
    for f in fractions:
        rows.append(("update", f, len(reference), np.median(upd[f]) * 1e6, len(upd[f])))
        rows.append(("backtrace", f, len(reference), np.median(back[f]) * 1e6, len(back[f])))
    for m in reference_lengths:
        al = OnlineAligner(_resample(reference, m), weights, path_weighting=True, dtype=dtype)
        times = []
        for _ in range(repeats):
            for q in queries:
                al.reset(len(q))
                for frame in q:
                    t0 = time.perf_counter()
                    al.push(frame)
                    times.append(time.perf_counter() - t0)
        rows.append(("update", 1.0, m, np.median(times) * 1e6, len(times)))
    return pd.DataFrame(rows, columns=["measure", "fraction", "reference_length",
                                       "median_us", "n"])
