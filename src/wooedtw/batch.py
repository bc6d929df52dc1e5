"""`BatchEvaluator`: alignment error of many pairs for a whole batch of joint weights.

This is the fitness of the CMA-ES weight optimisation: one call scores one generation.
The kernel runs the recursion once per (pair, weight vector) with the weight vectors in
the innermost, vectorised loop, reads every prefix fraction from that single pass (a
prefix's open-end alignment is a backtrace from its own row) and stores one byte per cell
and weight vector for the backtraces. It computes in float32 by default; `align` is the
exact float64 reference (the tests bound the difference).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from ._checks import as_diagonal_weight, as_labels, as_rotations, same_joints
from .alignment import check_backtrace, reference_layout


def prefix_length(n_frames: int, fraction: float, minimum: int = 3) -> int:
    """Number of input frames observed at `fraction` of an `n_frames` input.

    ``round(fraction * n_frames)`` (halves up), at least `minimum` and at most `n_frames`.
    """
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction: must be in (0, 1], got {fraction!r}")
    return int(min(n_frames, max(minimum, np.floor(fraction * n_frames + 0.5))))


@njit(cache=True)
def _pair_quality(q, ref, qlab, rlab, w, wsum, rows, diag_w, plw, ratio, open_end, choice,
                  out):
    n = q.shape[0]
    k_joints = q.shape[1]
    m = ref.shape[2]
    nb = w.shape[1]
    zero = wsum[0] - wsum[0]
    one = zero + diag_w / diag_w
    absdot = np.empty((k_joints, m), dtype=ref.dtype)
    d_prev = np.empty((m, nb), dtype=ref.dtype)
    d_cur = np.empty((m, nb), dtype=ref.dtype)
    l_prev = np.empty((m, nb), dtype=ref.dtype)
    l_cur = np.empty((m, nb), dtype=ref.dtype)
    cost = np.empty(nb, dtype=ref.dtype)
    n_frac = rows.shape[0]
    ends = np.zeros((n_frac, nb), dtype=np.int64)
    for i in range(n):
        for d in range(k_joints):
            a = q[i, d, 0]
            b = q[i, d, 1]
            c = q[i, d, 2]
            e = q[i, d, 3]
            for j in range(m):
                absdot[d, j] = abs(a * ref[d, 0, j] + b * ref[d, 1, j] + c * ref[d, 2, j]
                                   + e * ref[d, 3, j])
        for j in range(m):
            for t in range(nb):
                cost[t] = wsum[t]
            for d in range(k_joints):
                a = absdot[d, j]
                for t in range(nb):
                    cost[t] -= w[d, t] * a
            if i == 0:
                for t in range(nb):
                    mc = max(cost[t], zero)
                    if j == 0:
                        d_cur[j, t] = mc
                        l_cur[j, t] = one
                    else:
                        d_cur[j, t] = d_cur[j - 1, t] + mc
                        l_cur[j, t] = l_cur[j - 1, t] + one
                    choice[i, j, t] = 1
            elif j == 0:
                for t in range(nb):
                    d_cur[j, t] = d_prev[j, t] + max(cost[t], zero)
                    l_cur[j, t] = l_prev[j, t] + one
                    choice[i, j, t] = 2
            elif plw:
                for t in range(nb):
                    mc = max(cost[t], zero)
                    dd = d_prev[j - 1, t]
                    ldd = l_prev[j - 1, t]
                    dl = d_cur[j - 1, t]
                    lld = l_cur[j - 1, t]
                    du = d_prev[j, t]
                    lud = l_prev[j, t]
                    # forward: smallest (D + M) / (L + 1); ties diag, left, up
                    bc = dd + diag_w * mc
                    bl = ldd + one
                    fs = 0
                    cl = dl + mc
                    ll = lld + one
                    tl = cl * bl < bc * ll
                    bc = cl if tl else bc
                    bl = ll if tl else bl
                    fs = 1 if tl else fs
                    cu = du + mc
                    lu = lud + one
                    tu = cu * bl < bc * lu
                    d_cur[j, t] = cu if tu else bc
                    l_cur[j, t] = lu if tu else bl
                    fs = 2 if tu else fs
                    if ratio:
                        # the paper's backtrace: smallest D / L among the predecessors
                        rs = 0
                        rd = dd
                        rl = ldd
                        tl = dl * rl < rd * lld
                        rd = dl if tl else rd
                        rl = lld if tl else rl
                        rs = 1 if tl else rs
                        tu = du * rl < rd * lud
                        rs = 2 if tu else rs
                        choice[i, j, t] = rs
                    else:
                        choice[i, j, t] = fs
            else:
                for t in range(nb):
                    mc = max(cost[t], zero)
                    bc = d_prev[j - 1, t] + diag_w * mc
                    fs = 0
                    cl = d_cur[j - 1, t] + mc
                    tl = cl < bc
                    bc = cl if tl else bc
                    fs = 1 if tl else fs
                    cu = d_prev[j, t] + mc
                    tu = cu < bc
                    d_cur[j, t] = cu if tu else bc
                    choice[i, j, t] = 2 if tu else fs
        for f in range(n_frac):
            if rows[f] != i:
                continue
            for t in range(nb):
                best = m - 1
                if open_end:
                    best = 0
                    for j in range(1, m):
                        if plw:
                            better = d_cur[j, t] * l_cur[best, t] < d_cur[best, t] * l_cur[j, t]
                        else:
                            better = d_cur[j, t] < d_cur[best, t]
                        if better:
                            best = j
                ends[f, t] = best
        d_prev, d_cur = d_cur, d_prev
        l_prev, l_cur = l_cur, l_prev
    for f in range(n_frac):
        for t in range(nb):
            i = rows[f]
            j = ends[f, t]
            agree = 0
            total = 0
            while True:
                total += 1
                if qlab[i] == rlab[j]:
                    agree += 1
                if i == 0 and j == 0:
                    break
                s = choice[i, j, t]
                if s == 0:
                    i -= 1
                    j -= 1
                elif s == 1:
                    j -= 1
                else:
                    i -= 1
            out[t, f] = agree / total


class BatchEvaluator:
    """Alignment quality of fixed (query, reference) pairs for batches of joint weights.

    Parameters
    ----------
    pairs : sequence of (query, reference, query_segments, reference_segments)
        Quaternion arrays (n, K, 4) and (m, K, 4) with a segment label per frame.
    fractions : sequence of float
        Fractions of each query observed, in (0, 1]; each gives the prefix of
        `prefix_length` frames, aligned open-end from the same pass.
    path_weighting, diagonal_weight, backtrace, open_end
        The recursion, as in `align`.
    dtype : {numpy.float32, numpy.float64}, default float32
        Precision of the kernel. float64 matches `align` except at exact ties.

    Examples
    --------
    >>> ev = BatchEvaluator(pairs, [0.5, 1.0])           # doctest: +SKIP
    >>> ev.error(np.ones((12, K)))                       # doctest: +SKIP
    """

    def __init__(self, pairs: Sequence, fractions: Sequence[float], *, path_weighting=True,
                 diagonal_weight=1.0, backtrace="ratio", open_end=True, dtype=np.float32):
        if len(pairs) == 0:
            raise ValueError("pairs: is empty")
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError(f"dtype: must be float32 or float64, got {self.dtype}")
        self.fractions = np.asarray(fractions, dtype=np.float64)
        if self.fractions.ndim != 1 or self.fractions.size == 0:
            raise ValueError("fractions: expected a non-empty list of fractions")
        self.path_weighting = bool(path_weighting)
        self.diagonal_weight = as_diagonal_weight(diagonal_weight)
        self.ratio = check_backtrace(backtrace) == "ratio"
        self.open_end = bool(open_end)
        self._pairs = []
        n_joints = None
        for p, pair in enumerate(pairs):
            if len(pair) != 4:
                raise ValueError(
                    f"pairs[{p}]: expected (query, reference, query_segments, "
                    "reference_segments)"
                )
            q = as_rotations(pair[0], f"pairs[{p}] query")
            r = as_rotations(pair[1], f"pairs[{p}] reference")
            same_joints(q, r)
            if n_joints is not None and q.shape[1] != n_joints:
                raise ValueError(f"pairs[{p}]: has {q.shape[1]} joints, earlier pairs {n_joints}")
            n_joints = q.shape[1]
            qs = as_labels(pair[2], q.shape[0], f"pairs[{p}] query_segments")
            rs = as_labels(pair[3], r.shape[0], f"pairs[{p}] reference_segments")
            _, codes = np.unique(np.concatenate([qs, rs]), return_inverse=True)
            rows = np.array(
                [prefix_length(q.shape[0], f) - 1 for f in self.fractions], dtype=np.int64
            )
            self._pairs.append((
                np.ascontiguousarray(q, dtype=self.dtype),
                np.ascontiguousarray(reference_layout(r), dtype=self.dtype),
                codes[: q.shape[0]].astype(np.int64),
                codes[q.shape[0]:].astype(np.int64),
                rows,
            ))
        self.n_joints = n_joints
        self.n_cells = sum(q.shape[0] * r.shape[2] for q, r, *_ in self._pairs)
        self._max_n = max(q.shape[0] for q, *_ in self._pairs)
        self._max_m = max(r.shape[2] for _, r, *_ in self._pairs)

    @property
    def n_pairs(self) -> int:
        return len(self._pairs)

    def quality(self, weights) -> np.ndarray:
        """Alignment quality, shape (B, pairs, fractions), for weights of shape (B, K)."""
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1:
            w = w[None, :]
        if w.ndim != 2 or w.shape[1] != self.n_joints:
            raise ValueError(
                f"weights: expected shape (batch, {self.n_joints}), got {np.shape(weights)}"
            )
        if not np.isfinite(w).all() or (w < 0).any():
            raise ValueError("weights: must be finite and non-negative")
        nb = w.shape[0]
        wt = np.ascontiguousarray(w.T, dtype=self.dtype)
        wsum = w.sum(axis=1).astype(self.dtype)
        choice = np.empty((self._max_n, self._max_m, nb), dtype=np.uint8)
        out = np.empty((nb, self.n_pairs, self.fractions.size))
        res = np.empty((nb, self.fractions.size))
        dw = self.dtype.type(self.diagonal_weight)
        for p, (q, r, ql, rl, rows) in enumerate(self._pairs):
            _pair_quality(q, r, ql, rl, wt, wsum, rows, dw, self.path_weighting, self.ratio,
                          self.open_end, choice, res)
            out[:, p, :] = res
        return out

    def error(self, weights) -> np.ndarray:
        """Summed alignment error ``sum(1 - quality)`` over pairs and fractions, shape (B,)."""
        return (1.0 - self.quality(weights)).sum(axis=(1, 2))
