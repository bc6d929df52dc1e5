"""Input checks shared by the public functions: one clear ValueError per problem."""

from __future__ import annotations

import numpy as np

#: Quaternions shorter than this are treated as missing data, not as rotations.
MIN_NORM = 1e-8


def as_rotations(x, name: str, *, ndim: int = 3, normalise: bool = True) -> np.ndarray:
    """Return `x` as a C-contiguous float64 array of checked (by default unit) quaternions.

    `ndim` is 3 for a sequence (frames, joints, 4) and 2 for one frame (joints, 4).
    Non-unit quaternions are normalised; NaN, inf and zero-length ones are rejected.
    """
    a = np.asarray(x, dtype=np.float64)
    shape = "(frames, joints, 4)" if ndim == 3 else "(joints, 4)"
    if a.ndim != ndim:
        raise ValueError(f"{name}: expected an array of shape {shape}, got shape {a.shape}")
    if a.shape[-1] != 4:
        raise ValueError(
            f"{name}: last axis must hold 4 quaternion components (w, x, y, z), got {a.shape[-1]}"
        )
    if a.size == 0:
        raise ValueError(f"{name}: is empty (shape {a.shape})")
    if not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a))[0]
        where = tuple(int(v) for v in bad)
        raise ValueError(f"{name}: contains NaN or inf (first at index {where})")
    norm = np.sqrt(np.einsum("...c,...c->...", a, a))
    if (norm < MIN_NORM).any():
        bad = np.argwhere(norm < MIN_NORM)[0]
        raise ValueError(
            f"{name}: zero-length quaternion at index {tuple(int(v) for v in bad)}"
        )
    return np.ascontiguousarray(a / norm[..., None] if normalise else a)


def as_weights(weights, n_joints: int, name: str = "weights") -> np.ndarray:
    """Return joint weights as float64 (K,), uniform ones where `weights` is None."""
    if weights is None:
        return np.ones(n_joints)
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 1 or w.shape[0] != n_joints:
        raise ValueError(f"{name}: expected {n_joints} joint weights, got shape {w.shape}")
    if not np.isfinite(w).all():
        raise ValueError(f"{name}: contains NaN or inf")
    if (w < 0).any():
        raise ValueError(f"{name}: must be non-negative, got min {w.min():g}")
    return np.ascontiguousarray(w)


def same_joints(query: np.ndarray, reference: np.ndarray) -> None:
    if query.shape[-2] != reference.shape[-2]:
        raise ValueError(
            f"query has {query.shape[-2]} joints but reference has {reference.shape[-2]}"
        )


def as_diagonal_weight(value) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"diagonal_weight: must be a positive finite number, got {value!r}")
    return v


def as_labels(x, length: int, name: str) -> np.ndarray:
    a = np.asarray(x)
    if a.ndim != 1 or a.shape[0] != length:
        raise ValueError(f"{name}: expected {length} labels, one per frame, got shape {a.shape}")
    return a
