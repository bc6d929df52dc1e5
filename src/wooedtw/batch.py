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
from ._lanes import LANES, forward_row, ratio_row, weighted_lanes  # 2 x 8 f32, 4 x 4 f64
from .alignment import check_backtrace, reference_layout


def prefix_length(n_frames: int, fraction: float, minimum: int = 3) -> int:
    """Number of input frames observed at `fraction` of an `n_frames` input.

    ``round(fraction * n_frames)`` (halves up), at least `minimum` and at most `n_frames`.
    """
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction: must be in (0, 1], got {fraction!r}")
    return int(min(n_frames, max(minimum, np.floor(fraction * n_frames + 0.5))))


@njit(cache=True)
def _absdot(q, i, ref, out):
    """|q_i,d . r_d,j| for every joint d and reference frame j (weight independent)."""
    for d in range(q.shape[1]):
        a = q[i, d, 0]
        b = q[i, d, 1]
        c = q[i, d, 2]
        e = q[i, d, 3]
        for j in range(ref.shape[2]):
            out[d, j] = abs(a * ref[d, 0, j] + b * ref[d, 1, j] + c * ref[d, 2, j]
                            + e * ref[d, 3, j])


# Planes of the per-pair state array ``s`` (6, m, LANES): D and L of the even and odd
# query rows, minus the local cost of the current row, and its choice codes. Keeping all
# that the lane loops touch in one array lets LLVM prove that a store of one lane cannot
# alias a load of the next (their offsets differ modulo a plane row), so the 16 lanes
# become SIMD vectors (measured: about 8x faster than lanes spread over several arrays);
# each plane is contiguous, so `weighted_lanes` writes the costs and one flat loop reads
# the codes.
_COST, _CODE = 4, 5


@njit(cache=True, inline="always")
def _dp_lanes(s, m, pd, pl, cd, cl, diag_w, one, zero, tiny, plw, ratio, i, choice):
    """One query row (i >= 1) of the recursion for all lanes: previous row in (pd, pl),
    current row into (cd, cl)."""
    for t in range(LANES):
        s[cd, 0, t] = s[pd, 0, t] + max(-s[_COST, 0, t], zero)
        s[cl, 0, t] = s[pl, 0, t] + one
        s[_CODE, 0, t] = one + one
    if plw:
        # path-length weighting as vector code that carries the left neighbour in registers
        if ratio:
            ratio_row(s, pd, pl, cd, cl, diag_w, tiny)
        else:
            forward_row(s, pd, pl, cd, cl, diag_w, tiny)
        _store_codes(s, i, choice)
        return
    for j in range(1, m):
        for t in range(LANES):
            mc = max(-s[_COST, j, t], zero)
            c_d = s[pd, j - 1, t] + diag_w * mc
            c_u = s[pd, j, t] + mc
            take_d = c_d <= c_u
            bc = c_d if take_d else c_u
            c_l = s[cd, j - 1, t] + mc
            take_l = (c_l < bc) | ((c_l == bc) & ~take_d)
            s[cd, j, t] = min(c_l, bc)
            s[_CODE, j, t] = one if take_l else (zero if take_d else one + one)
    _store_codes(s, i, choice)


@njit(cache=True)
def _store_codes(s, i, choice):
    codes = s[_CODE].reshape(-1)
    row = choice[i].reshape(-1)
    for k in range(codes.shape[0]):
        row[k] = np.uint8(codes[k])


#: open-end choices: smallest D, smallest D / L, smallest D / (n + j) (n query frames so
#: far, j + 1 reference frames: dtw-python's normalisation of symmetric2, "N+M")
END_MODES = {"raw": 0, "ratio": 1, "n+m": 2}


@njit(cache=True)
def _open_ends(s, cd, cl, end_mode, open_end, f, ends, i):
    m = s.shape[1]
    for t in range(LANES):
        ends[f, t] = 0 if open_end else m - 1
    if not open_end:
        return
    one = s[cl, 0, 0] / s[cl, 0, 0]
    for t in range(LANES):
        bd = s[cd, 0, t]
        bl = s[cl, 0, t] if end_mode == 1 else (i + 1) * one + one
        for j in range(1, m):
            dj = s[cd, j, t]
            if end_mode == 0:
                better = dj < bd
                lj = bl
            else:
                # D / L or D / (n + j), cross-multiplied; the first frame wins ties
                lj = s[cl, j, t] if end_mode == 1 else (i + j + 2) * one
                better = dj * bl < bd * lj
            if better:
                bd = dj
                bl = lj
                ends[f, t] = j


@njit(cache=True)
def _trace_quality(choice, rows, ends, qlab, rlab, n_lanes, out, ends_out):
    """Share of agreeing labels along the backtrace from each fraction's end cell."""
    for f in range(rows.shape[0]):
        for t in range(n_lanes):
            i = rows[f]
            j = ends[f, t]
            agree = 0
            total = 0
            while True:
                total += 1
                agree += qlab[i] == rlab[j]
                if i == 0 and j == 0:
                    break
                code = choice[i, j, t]
                if code != 2:
                    j -= 1
                if code != 1:
                    i -= 1
            out[t, f] = agree / total
            ends_out[t, f] = ends[f, t]


@njit(cache=True)
def _pair_quality(q, ref, qlab, rlab, w, wsum, rows, diag_w, tiny, plw, ratio, open_end,
                  end_mode, n_lanes, choice, out, ends_out):
    """Quality at each fraction for one pair and up to 16 weight vectors (lanes of ``w``).

    Choice codes per cell and lane: 0 diagonal, 1 left, 2 up, as in `_kernels`; with
    ``ratio`` they record the paper's backtrace (smallest D / L predecessor), otherwise the
    forward choice.
    """
    n = q.shape[0]
    m = ref.shape[2]
    zero = wsum[0] - wsum[0]
    one = diag_w / diag_w
    k_joints = q.shape[1]
    absdot = np.ones((k_joints + 1, m), dtype=ref.dtype)  # the last row stays ones
    w_ext = np.empty((k_joints + 1, LANES), dtype=ref.dtype)
    w_ext[:k_joints] = w
    w_ext[k_joints] = -wsum
    s = np.empty((6, m, LANES), dtype=ref.dtype)
    ends = np.zeros((rows.shape[0], LANES), dtype=np.int64)
    for i in range(n):
        _absdot(q, i, ref, absdot)
        # minus the local cost of every cell of the row for every lane, straight into the
        # cost plane: sum_d w_dt |q.r|_dj - wsum_t (the last row of absdot is ones)
        weighted_lanes(absdot, w_ext, s[_COST])
        even = i % 2 == 0
        if i == 0:
            for t in range(LANES):
                s[0, 0, t] = max(-s[_COST, 0, t], zero)
                s[1, 0, t] = one
                choice[0, 0, t] = 0
            for j in range(1, m):
                for t in range(LANES):
                    s[0, j, t] = s[0, j - 1, t] + max(-s[_COST, j, t], zero)
                    s[1, j, t] = s[1, j - 1, t] + one
                    choice[0, j, t] = 1
        elif even:
            _dp_lanes(s, m, 2, 3, 0, 1, diag_w, one, zero, tiny, plw, ratio, i, choice)
        else:
            _dp_lanes(s, m, 0, 1, 2, 3, diag_w, one, zero, tiny, plw, ratio, i, choice)
        for t in range(LANES):
            choice[i, 0, t] = 2
        for f in range(rows.shape[0]):
            if rows[f] == i:
                if even:
                    _open_ends(s, 0, 1, end_mode, open_end, f, ends, i)
                else:
                    _open_ends(s, 2, 3, end_mode, open_end, f, ends, i)
    _trace_quality(choice, rows, ends, qlab, rlab, n_lanes, out, ends_out)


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
    end : {"raw", "ratio", "n+m"}, optional
        The open-end choice: smallest D, D / L, or D / (n + j) (dtw-python's normalisation
        of ``symmetric2``). Default: "ratio" with path weighting, else "raw", as `align`.
    dtype : {numpy.float32, numpy.float64}, default float32
        Precision of the kernel. float64 matches `align` except at exact ties.

    Examples
    --------
    >>> ev = BatchEvaluator(pairs, [0.5, 1.0])           # doctest: +SKIP
    >>> ev.error(np.ones((12, K)))                       # doctest: +SKIP
    """

    def __init__(self, pairs: Sequence, fractions: Sequence[float], *, path_weighting=True,
                 diagonal_weight=1.0, backtrace="ratio", open_end=True, dtype=np.float32,
                 end=None):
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
        end = end or ("ratio" if self.path_weighting else "raw")
        if end not in END_MODES:
            raise ValueError(f"end: must be one of {list(END_MODES)}, got {end!r}")
        if end == "ratio" and not self.path_weighting:
            raise ValueError("end: 'ratio' (D / L) needs path_weighting (L is not tracked)")
        self.end = end
        self.end_mode = END_MODES[end]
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

    def last_frame(self, pair: int, fraction: int) -> int:
        """Index of the last query frame observed for `pair` at fraction number `fraction`."""
        return int(self._pairs[pair][4][fraction])

    def quality(self, weights) -> np.ndarray:
        """Alignment quality, shape (B, pairs, fractions), for weights of shape (B, K)."""
        return self.evaluate(weights)[0]

    def evaluate(self, weights) -> tuple[np.ndarray, np.ndarray]:
        """Quality and end frame (reference frame matched to the last observed frame), each
        of shape (B, pairs, fractions), for weights of shape (B, K)."""
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1:
            w = w[None, :]
        if w.ndim != 2 or w.shape[1] != self.n_joints:
            raise ValueError(
                f"weights: expected shape (batch, {self.n_joints}), got {np.shape(weights)}"
            )
        if not np.isfinite(w).all() or (w < 0).any():
            raise ValueError("weights: must be finite and non-negative")
        choice = np.empty((self._max_n, self._max_m, LANES), dtype=np.uint8)
        out = np.empty((w.shape[0], self.n_pairs, self.fractions.size))
        ends = np.empty((w.shape[0], self.n_pairs, self.fractions.size), dtype=np.int64)
        res = np.empty((LANES, self.fractions.size))
        res_ends = np.empty((LANES, self.fractions.size), dtype=np.int64)
        dw = self.dtype.type(self.diagonal_weight)
        tiny = np.finfo(self.dtype).smallest_subnormal
        for start in range(0, w.shape[0], LANES):
            block = w[start:start + LANES]
            nb = block.shape[0]
            # padded lanes carry zero weights and are dropped
            wt = np.zeros((self.n_joints, LANES), dtype=self.dtype)
            wt[:, :nb] = block.T
            wsum = wt.sum(axis=0, dtype=np.float64).astype(self.dtype)
            for p, (q, r, ql, rl, rows) in enumerate(self._pairs):
                _pair_quality(q, r, ql, rl, wt, wsum, rows, dw, tiny, self.path_weighting,
                              self.ratio, self.open_end, self.end_mode, nb, choice, res,
                              res_ends)
                out[start:start + nb, p, :] = res[:nb]
                ends[start:start + nb, p, :] = res_ends[:nb]
        return out, ends

    def error(self, weights) -> np.ndarray:
        """Summed alignment error ``sum(1 - quality)`` over pairs and fractions, shape (B,)."""
        return (1.0 - self.quality(weights)).sum(axis=(1, 2))
