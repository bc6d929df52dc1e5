"""numba kernels of the live layer: the rest-relative frame transform, the largest joint
turn between two frames, and the monitor's per-frame intake made of them (one call per
frame instead of three). They call nothing from other files, so numba's cache stays valid
on its own."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def relative_frame(rest_conj, frame, out, seen):
    """``out[k] = rest[k]^-1 * frame[k]`` for unit quaternions (w, x, y, z) per joint, with
    `rest_conj` the conjugate of the rest pose (K, 4). A quaternion of `frame` that is
    NaN, inf or has zero length (a joint not measured) leaves ``out[k]`` as it was (the
    last good value) and sets ``seen[k] = False``. Returns the number of such joints."""
    unseen = 0
    for k in range(frame.shape[0]):
        w, x, y, z = frame[k, 0], frame[k, 1], frame[k, 2], frame[k, 3]
        n = w * w + x * x + y * y + z * z
        if not (n > 1e-12 and n < np.inf):
            seen[k] = False
            unseen += 1
            continue
        seen[k] = True
        n = 1.0 / np.sqrt(n)
        w, x, y, z = w * n, x * n, y * n, z * n
        a, b, c, e = rest_conj[k, 0], rest_conj[k, 1], rest_conj[k, 2], rest_conj[k, 3]
        out[k, 0] = a * w - b * x - c * y - e * z
        out[k, 1] = a * x + b * w + c * z - e * y
        out[k, 2] = a * y - b * z + c * w + e * x
        out[k, 3] = a * z + b * y - c * x + e * w
    return unseen


@njit(cache=True, inline="always")
def _dot_and_norms(prev, frame, k):
    """Channel k of two frames (C, 4): their dot product and the product of their squared
    norms."""
    dot = 0.0
    na = 0.0
    nb = 0.0
    for c in range(4):
        dot += prev[k, c] * frame[k, c]
        na += prev[k, c] * prev[k, c]
        nb += frame[k, c] * frame[k, c]
    return dot, na * nb


@njit(cache=True)
def largest_motion(prev, frame, kind, scale, frame_rate):
    """How fast the fastest channel moves between two frames (C, 4), in degrees per
    second: a rotation's turn (sign invariant), a lifted vector's angle, and an angular
    rate's own magnitude (kind 0, 1, 2; `scale` the rate's lift scale). Frames need not be
    normalised; a zero or non-finite channel (not seen yet, missing) counts as still."""
    worst = 0.0
    for k in range(frame.shape[0]):
        if kind[k] == 2:
            w = frame[k, 0]
            v = np.sqrt(frame[k, 1] ** 2 + frame[k, 2] ** 2 + frame[k, 3] ** 2)
            if w > 0.0 and v < np.inf:
                worst = max(worst, np.degrees(scale[k] * v / w))
            continue
        dot, nn = _dot_and_norms(prev, frame, k)
        if not (nn > 0.0 and nn < np.inf):
            continue
        cosine = min(abs(dot) / np.sqrt(nn), 1.0)
        angle = np.degrees(np.arccos(cosine))
        worst = max(worst, (2.0 * angle if kind[k] == 0 else angle) * frame_rate)
    return worst


@njit(cache=True)
def take_frame(rest_conj, frame, out, seen, absolute, relative, t, lag, kind, scale,
               frame_rate):
    """The monitor's per-frame intake in one call: `relative_frame` of `frame` into `out`
    and `seen`; unless no channel is measured, frame `t` as received (channels not
    measured held at frame t - 1's) into ring buffer row ``t % n`` of `absolute` and its
    rest-relative frame into the same row of `relative`, and the `largest_motion` between
    frame ``t - lag`` and it (per second, `frame_rate` / `lag`). Returns the number of
    channels not measured and that motion (0 where none is measured)."""
    unseen = relative_frame(rest_conj, frame, out, seen)
    k_joints = frame.shape[0]
    if unseen == k_joints:
        return unseen, 0.0
    n = absolute.shape[0]
    i = t % n
    held = (t - 1) % n
    for k in range(k_joints):
        for c in range(4):
            absolute[i, k, c] = frame[k, c] if seen[k] else absolute[held, k, c]
            relative[i, k, c] = out[k, c]
    return unseen, largest_motion(absolute[(t - lag) % n], absolute[i], kind, scale,
                                  frame_rate / lag)
