"""Summaries of a data set: what `wooedtw info` prints."""

from __future__ import annotations

import numpy as np
import pandas as pd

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
