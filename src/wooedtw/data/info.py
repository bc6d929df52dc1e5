"""Summaries of a data set: what `wooedtw info` prints."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from .mirroring import side_of
from .recording import Dataset
from .rotations import angle_deg


def summary(ds: Dataset) -> dict:
    frames = np.array([r.n_frames for r in ds])
    seg = np.concatenate([r.segments for r in ds])
    share = np.bincount(seg, minlength=len(ds.segment_names)) / seg.size
    rates = sorted({r.frame_rate for r in ds})
    return {
        "action": ds.action,
        "recordings": len(ds),
        "subjects": len(ds.subjects),
        "joints": len(ds.joint_names),
        "frames": int(frames.sum()),
        "frames per recording (min/median/max)": (int(frames.min()), float(np.median(frames)),
                                                  int(frames.max())),
        "frame rate": rates[0] if len(rates) == 1 else rates,
        "duration s (median)": float(np.median(frames / np.array([r.frame_rate for r in ds]))),
        "segment share": {n: round(float(s), 3) for n, s in zip(ds.segment_names, share,
                                                                strict=True)},
    }


def joint_ranges(ds: Dataset, joints=None) -> pd.DataFrame:
    """Per joint: the 95th percentile over recordings of the largest rotation angle away
    from the recording's first frame (degrees), and its median; a plausibility check of
    motion ranges (knee and hip flexion, trunk lean) between data sets."""
    names = list(ds.joint_names) if joints is None else list(joints)
    rows = []
    for name in names:
        k = ds.joint_names.index(name)
        peaks = []
        for r in ds:
            q0 = r.rotations[0, k]
            q = r.rotations[:, k]
            # angle of q0^-1 q: |w| of the relative quaternion is |q0 . q|
            rel = np.abs(q @ q0)
            peaks.append(float(angle_deg(np.column_stack([rel, np.zeros((len(q), 3))])).max()))
        rows.append((name, float(np.median(peaks)), float(np.percentile(peaks, 95))))
    return pd.DataFrame(rows, columns=["joint", "median_peak_deg", "p95_peak_deg"])


def movement_ranges(files: Sequence, tables: Callable, progress=None) -> pd.DataFrame:
    """What moves in a folder of recordings, per side: `tables(file)` gives per kind
    (``angle``, ``marker``) the values (T, N, 3) (NaN where missing), their names, the
    names of the 3 components and the unit. Per name and component its range in each
    recording (95th minus 5th percentile): the 90th percentile over recordings
    (``range_p90``: what moves in a movement that some do with the other limb) and the
    median, with the side of the body the name says (left, right or midline); largest
    first."""
    ranges, meta = {}, {}
    for count, f in enumerate(files, start=1):
        for kind, (x, names, comps, unit) in tables(f).items():
            with warnings.catch_warnings():  # a name missing throughout a file
                warnings.simplefilter("ignore", RuntimeWarning)
                ranges.setdefault(kind, []).append(np.nanpercentile(x, 95, axis=0)
                                                   - np.nanpercentile(x, 5, axis=0))
            meta[kind] = (tuple(names), comps, unit)
        if progress is not None:
            progress(count, len(files))
    rows = []
    for kind, every in ranges.items():
        names, comps, unit = meta[kind]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            arr = np.array(every)
            med, most = np.nanmedian(arr, axis=0), np.nanpercentile(arr, 90, axis=0)
        for k, name in enumerate(names):
            side = side_of(name, names) or "midline"
            for c, comp in enumerate(comps):
                rows.append((kind, name, comp, side, float(most[k, c]), float(med[k, c]),
                             unit))
    table = pd.DataFrame(rows, columns=["kind", "name", "component", "side", "range_p90",
                                        "range_median", "unit"])
    return table.sort_values(["kind", "range_p90"], ascending=[True, False],
                             ignore_index=True)
