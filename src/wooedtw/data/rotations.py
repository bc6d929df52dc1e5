"""Quaternion helpers on top of scipy's rotations (scalar-first (w, x, y, z) here)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp


def to_wxyz(rot: Rotation) -> np.ndarray:
    """scipy rotations (scalar last) -> array (..., 4) scalar first."""
    q = rot.as_quat()
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def from_wxyz(q: np.ndarray) -> Rotation:
    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(np.concatenate([q[..., 1:], q[..., :1]], axis=-1))


def euler_to_wxyz(angles_deg: np.ndarray, seq: str) -> np.ndarray:
    """Euler angles (..., 3) in degrees, axes `seq` (scipy: upper case intrinsic, lower
    case extrinsic) -> unit quaternions (..., 4) (w, x, y, z)."""
    a = np.asarray(angles_deg, dtype=float)
    flat = a.reshape(-1, 3)
    q = to_wxyz(Rotation.from_euler(seq, flat, degrees=True))
    return q.reshape(a.shape[:-1] + (4,))


def rest_pose(frames: np.ndarray) -> np.ndarray:
    """Mean rotation (K, 4) of frames (T, K, 4): sign-aligned to the first, averaged,
    normalised (a good mean for rotations that stay close together, as at rest)."""
    q = np.asarray(frames, dtype=np.float64)
    sign = np.sign(np.einsum("tkc,kc->tk", q, q[0]))
    sign[sign == 0] = 1
    mean = (q * sign[..., None]).mean(axis=0)
    return mean / np.linalg.norm(mean, axis=-1, keepdims=True)


def relative_to_first(q: np.ndarray) -> np.ndarray:
    """Rotations (T, 4) expressed relative to the first frame: q_0^-1 q_t."""
    r = from_wxyz(q)
    return to_wxyz(r[0].inv() * r)


def without_heading(q: np.ndarray, vertical: str) -> np.ndarray:
    """Rotations (T, 4) with their turn about the `vertical` axis ('x', 'y' or 'z')
    taken out: the swing-twist decomposition ``q = twist * swing`` about that axis gives
    the heading (twist); what is left (``twist^-1 q``) is how the body is tilted, the same
    whichever way a person faces the room."""
    q = np.asarray(q, dtype=np.float64)
    axis = {"x": 1, "y": 2, "z": 3}[vertical]
    twist = np.zeros_like(q)
    twist[:, 0] = q[:, 0]
    twist[:, axis] = q[:, axis]
    norm = np.linalg.norm(twist, axis=1, keepdims=True)
    twist = np.where(norm > 1e-12, twist / np.where(norm > 1e-12, norm, 1.0),
                     [1.0, 0.0, 0.0, 0.0])
    return to_wxyz(from_wxyz(twist).inv() * from_wxyz(q))


def angle_deg(q: np.ndarray) -> np.ndarray:
    """Rotation angle in degrees of unit quaternions (..., 4), sign invariant."""
    w = np.clip(np.abs(np.asarray(q)[..., 0]), 0.0, 1.0)
    return np.degrees(2.0 * np.arccos(w))


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The (start, stop) of every run of True in a 1-D mask (stop exclusive)."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask).astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(),
                    strict=True))


def fill_gaps(rotations: np.ndarray, max_gap: int, where: str) -> tuple[np.ndarray, int]:
    """Fill runs of missing (NaN) frames per joint by spherical interpolation.

    Runs longer than `max_gap` frames, and runs touching the first or last frame, raise
    ValueError naming `where`, the joint and the frames. Returns the filled copy and the
    number of frames filled.
    """
    out = np.array(rotations, dtype=float)
    filled = 0
    missing = ~np.isfinite(out).all(axis=-1)
    n = out.shape[0]
    for k in np.flatnonzero(missing.any(axis=0)):
        for start, stop in runs(missing[:, k]):
            length = stop - start
            if start == 0 or stop == n:
                raise ValueError(f"{where}: joint {k} has {length} missing frames at the "
                                 f"{'start' if start == 0 else 'end'} (frames {start}-"
                                 f"{stop - 1}); cannot interpolate")
            if length > max_gap:
                raise ValueError(f"{where}: joint {k} misses frames {start}-{stop - 1} "
                                 f"({length} > max_gap {max_gap})")
            ends = from_wxyz(out[[start - 1, stop], k])
            slerp = Slerp([start - 1, stop], ends)
            out[start:stop, k] = to_wxyz(slerp(np.arange(start, stop)))
            filled += length
    return out, filled


def fill_missing(rotations: np.ndarray, max_gap: int) -> tuple[np.ndarray, np.ndarray]:
    """Fill one joint's missing (NaN) frames without giving up on the recording.

    Inner runs up to `max_gap` frames are interpolated spherically; longer runs and runs
    touching the first or last frame are held at the nearest valid rotation, and a joint
    never seen is held at the identity. Returns the filled copy and the mask (T, K) of the
    held frames: they carry no measurement, and a cost should leave them out.
    """
    out = np.array(rotations, dtype=float)
    missing = ~np.isfinite(out).all(axis=-1)
    held = np.zeros(missing.shape, dtype=bool)
    n = out.shape[0]
    for k in np.flatnonzero(missing.any(axis=0)):
        miss = missing[:, k]
        if miss.all():
            out[:, k] = (1.0, 0.0, 0.0, 0.0)
            held[:, k] = True
            continue
        for start, stop in runs(miss):
            if start == 0 or stop == n or stop - start > max_gap:
                held[start:stop, k] = True
                continue
            ends = from_wxyz(out[[start - 1, stop], k])
            out[start:stop, k] = to_wxyz(Slerp([start - 1, stop], ends)(
                np.arange(start, stop)))
        valid = np.flatnonzero(~held[:, k])
        for t in np.flatnonzero(held[:, k]):  # the nearest valid frame, earlier on ties
            out[t, k] = out[valid[np.argmin(np.abs(valid - t))], k]
    return out, held
