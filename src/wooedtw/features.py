"""Derived per-frame features that ride on the quaternion cost: how each joint is turning.

Derivative DTW (Keogh and Pazzani 2001) compares how signals change, not only where they
are. For joint rotations the change is a rotation too: `with_turning` appends, for every
joint, a pseudo-joint holding the rotation from `lag` frames ago to now,
``q_{t-lag}^-1 q_t``, its angle multiplied by `gain` (at most a half turn) so that it
weighs like a pose difference. It is causal (frame t uses frames t-lag and t only; the
first frames use the first one) and invariant to the quaternion sign, and the study's
cost, kernels and CMA-ES then treat it like any joint: the optimised weights decide the
mix of pose and turning per joint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from .recording import Dataset
from .rotations import from_wxyz, to_wxyz

SUFFIX = " turning"


def turning(rotations: np.ndarray, lag: int, gain: float) -> np.ndarray:
    """Per frame and joint the rotation over the last `lag` frames, angle times `gain`
    (frames before `lag` turn from the first frame), as unit quaternions (T, K, 4)."""
    q = np.asarray(rotations, dtype=np.float64)
    if lag < 1 or not gain > 0:
        raise ValueError(f"turning: lag must be >= 1 frame and gain > 0, got {lag}, {gain}")
    t, k = q.shape[:2]
    before = np.maximum(np.arange(t) - lag, 0)
    rel = from_wxyz(q[before].reshape(-1, 4)).inv() * from_wxyz(q.reshape(-1, 4))
    v = rel.as_rotvec() * gain
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    v *= np.minimum(1.0, 0.999 * np.pi / np.maximum(norm, 1e-300))  # never past a half turn
    scaled = type(rel).from_rotvec(v)
    return to_wxyz(scaled).reshape(t, k, 4)


def with_turning(ds: Dataset, lag_s: float = 0.1, gain: float = 4.0,
                 joints: Sequence[str] | None = None) -> Dataset:
    """The data set with a turning pseudo-joint (`turning`) appended per joint (or per
    joint in `joints`), named '<joint> turning'; a held (unmeasured) frame of a joint
    makes its turning unmeasured too."""
    names = list(joints) if joints is not None else list(ds.joint_names)
    unknown = [j for j in names if j not in ds.joint_names]
    if unknown:
        raise ValueError(f"features.turning.joints: unknown joints {unknown}")
    idx = [ds.joint_names.index(j) for j in names]
    recs = []
    for r in ds:
        lag = max(1, int(round(lag_s * r.frame_rate)))
        extra = turning(r.rotations[:, idx], lag, gain)
        missing = None
        if r.missing is not None:
            held = np.asarray(r.missing)[:, idx]
            before = np.maximum(np.arange(r.n_frames) - lag, 0)
            missing = np.concatenate([r.missing, held | held[before]], axis=1)
        recs.append(replace(r, rotations=np.concatenate([r.rotations, extra], axis=1),
                            missing=missing))
    return replace(ds, joint_names=tuple(ds.joint_names) + tuple(j + SUFFIX for j in names),
                   recordings=tuple(recs))
