"""`BatchEvaluator`: alignment error of many pairs for a whole batch of joint weights.

This is the fitness of the CMA-ES weight optimisation: one call scores one generation.
The kernel runs the recursion once per (pair, weight vector) with the weight vectors in
the innermost, vectorised loop (`_lanes.LANES` of them: the paper's 12 offspring) and
reads every prefix fraction from that single pass: each cell also carries the length of
the backtrace from it and how many of its cells have agreeing labels, so a prefix's
open-end alignment quality is read off its end cell, with no stored choices and no
backtrace. It computes in float32 by default; `align` is the exact float64 reference
(the tests bound the difference).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from .._checks import as_diagonal_weight, as_labels, as_rotations, same_joints
from ._kernels import band_limits
from ._lanes import (
    COST,
    LANES,
    forward_row,
    forward_row_unit,
    plain_row,
    plain_row_unit,
    ratio_row,
    ratio_row_unit,
    weighted_costs,
)
from .alignment import Band, band_args, check_backtrace, reference_layout


def prefix_length(n_frames: int, fraction: float, minimum: int = 3) -> int:
    """Number of input frames observed at `fraction` of an `n_frames` input.

    ``round(fraction * n_frames)`` (halves up), at least `minimum` and at most `n_frames`.
    """
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction: must be in (0, 1], got {float(fraction):g}")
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


# Planes of the per-pair state array ``s`` (7, m, LANES): D, L and V (see `ratio_row`) of
# the even query rows, of the odd ones, and the local costs of the current row (`COST`).
# Keeping all that the lane loops touch in one array lets LLVM prove that a store of one
# lane cannot alias a load of the next (their offsets differ modulo a plane row), so the
# lanes become SIMD vectors (measured: about 8x faster than lanes spread over several
# arrays); each plane is contiguous, so `weighted_costs` writes the costs straight in.
_EVEN, _ODD = 0, 3


@njit(cache=True, inline="always")
def _dp_lanes(s, m, p, c, inc, diag_w, one, tiny, plw, ratio):
    """One query row (i >= 1) of the recursion for all lanes: the previous row's D, L, V
    in planes p, p + 1, p + 2, the current row's into c, c + 1, c + 2."""
    pd, pl, pv = p, p + 1, p + 2
    cd, cl, cv = c, c + 1, c + 2
    for t in range(LANES):  # frame 0 has the cell above only
        s[cd, 0, t] = s[pd, 0, t] + s[COST, 0, t]
        s[cl, 0, t] = s[pl, 0, t] + one
        s[cv, 0, t] = s[pv, 0, t] + inc[0]
    # vector code that carries the left neighbour in registers
    unit = diag_w == one
    if plw and ratio:
        if unit:
            ratio_row_unit(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)
        else:
            ratio_row(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)
    elif plw:
        if unit:
            forward_row_unit(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)
        else:
            forward_row(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)
    elif unit:
        plain_row_unit(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)
    else:
        plain_row(s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny)


#: open-end choices: smallest D, smallest D / L, smallest D / (n + j) (n query frames so
#: far, j + 1 reference frames: dtw-python's normalisation of symmetric2, "N+M")
END_MODES = {"raw": 0, "ratio": 1, "n+m": 2}


@njit(cache=True)
def _read_quality(s, c, end_mode, open_end, i, base, n_lanes, f, best, out, ends_out,
                  cost_out):
    """The end frame of each lane's open-end alignment of rows 0 .. i (current planes from
    c), its quality, read off the end cell's V, and its D. ``best`` is (3, LANES)
    scratch."""
    m = s.shape[1]
    cd, cl, cv = c, c + 1, c + 2
    for t in range(LANES):  # frame 0
        best[0, t] = s[cd, 0, t]
        best[1, t] = s[cl, 0, t] if end_mode == 1 else i + 2.0
        best[2, t] = 0 if open_end else m - 1
    if open_end:
        for j in range(1, m):  # lanes innermost: one vector compare per frame
            ln = i + j + 2.0
            for t in range(LANES):
                dj = s[cd, j, t]
                lj = s[cl, j, t] if end_mode == 1 else ln
                # D, D / L or D / (n + j), cross-multiplied; the first frame wins ties
                better = dj < best[0, t] if end_mode == 0 else dj * best[1, t] < best[0, t] * lj
                best[0, t] = dj if better else best[0, t]
                best[1, t] = lj if better else best[1, t]
                best[2, t] = j if better else best[2, t]
    for t in range(n_lanes):
        end = np.int64(best[2, t])
        v = np.int64(s[cv, end, t])  # exact: V < base ** 2 fits the float's mantissa
        count = v // base
        out[t, f] = (v - count * base) / count
        ends_out[t, f] = end
        cost_out[t, f] = s[cd, end, t]


@njit(cache=True)
def _pair_quality(q, ref, qlab, rlab, w, wsum, rows, diag_w, tiny, plw, ratio, open_end,
                  end_mode, base, n_lanes, band, out, ends_out, cost_out):
    """Quality and end frame at each fraction for one pair and up to LANES weight vectors
    (lanes of ``w``), from one pass over the pair's cells.

    V follows the paper's backtrace (smallest D / L predecessor) with ``ratio``, otherwise
    the forward choice, as `align`'s backtrace does.
    """
    n = q.shape[0]
    m = ref.shape[2]
    one = diag_w / diag_w
    k_joints = q.shape[1]
    absdot = np.empty((k_joints, m), dtype=ref.dtype)
    w_ext = np.empty((k_joints + 1, LANES), dtype=ref.dtype)
    w_ext[:k_joints] = -w
    w_ext[k_joints] = wsum
    s = np.empty((7, m, LANES), dtype=ref.dtype)
    inc = np.empty(m, dtype=ref.dtype)
    best = np.empty((3, LANES))  # float64: the products below are exact for float32
    for i in range(n):
        _absdot(q, i, ref, absdot)
        # the local cost of every cell of the row for every lane, straight into the cost
        # plane: wsum_t - sum_d w_dt |q.r|_dj
        weighted_costs(absdot, w_ext, s[COST])
        if band[2] >= 0.0:  # infinite cost outside the band, as `_kernels.mask_row`
            lo, hi = band_limits(i, m, band)
            s[COST, :lo] = np.inf
            s[COST, hi + 1:] = np.inf
        for j in range(m):
            inc[j] = base + (qlab[i] == rlab[j])
        c = _EVEN if i % 2 == 0 else _ODD
        if i == 0:
            for t in range(LANES):
                s[0, 0, t] = s[COST, 0, t]
                s[1, 0, t] = one
                s[2, 0, t] = inc[0]
            for j in range(1, m):
                for t in range(LANES):
                    s[0, j, t] = s[0, j - 1, t] + s[COST, j, t]
                    s[1, j, t] = s[1, j - 1, t] + one
                    s[2, j, t] = s[2, j - 1, t] + inc[j]
        else:
            _dp_lanes(s, m, _ODD - c, c, inc, diag_w, one, tiny, plw, ratio)
        for f in range(rows.shape[0]):
            if rows[f] == i:
                _read_quality(s, c, end_mode, open_end, i, base, n_lanes, f, best, out,
                              ends_out, cost_out)


def _longest(dtype) -> int:
    """Most query plus reference frames a pair may have in the evaluator of `dtype`."""
    return (1 << (np.finfo(dtype).nmant + 1) // 2) - 1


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
    band : Band, optional
        Only with `open_end`: restrict every pair's paths to the band's window (`Band`,
        with each pair's reference length), as ``align(..., band=band)``.
    dtype : {numpy.float32, numpy.float64}, default float32
        Precision of the kernel. float64 matches `align` except at exact ties. float32
        takes pairs of up to 4095 query plus reference frames (the path counts each cell
        carries stay exact in its mantissa); longer pairs raise ValueError.

    Examples
    --------
    >>> ev = BatchEvaluator(pairs, [0.5, 1.0])           # doctest: +SKIP
    >>> ev.error(np.ones((12, K)))                       # doctest: +SKIP
    """

    def __init__(self, pairs: Sequence, fractions: Sequence[float], *, path_weighting=False,
                 diagonal_weight=1.0, backtrace="ratio", open_end=True, dtype=np.float32,
                 end=None, band: Band | None = None):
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
        if band is not None and not self.open_end:
            raise ValueError("band: is for open-end alignment (open_end=True)")
        self.band = band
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
                band_args(band, r.shape[0]),
            ))
        self.n_joints = n_joints
        self.n_cells = sum(q.shape[0] * r.shape[2] for q, r, *_ in self._pairs)
        # V (see `_lanes.ratio_row`) holds a path's cell count and agreeing cells in one
        # float as count * base + agreeing, exact while base ** 2 fits the float's mantissa
        limit = _longest(self.dtype)
        for p, (q, r, *_) in enumerate(self._pairs):
            if q.shape[0] + r.shape[2] > limit:
                raise ValueError(
                    f"pairs[{p}]: {q.shape[0]} query plus {r.shape[2]} reference frames exceed "
                    f"the {limit} the {self.dtype} evaluator counts exactly: use "
                    "dtype=numpy.float64"
                )
        longest = max(q.shape[0] + r.shape[2] for q, r, *_ in self._pairs)
        self._base = 1 << longest.bit_length()

    @property
    def n_pairs(self) -> int:
        return len(self._pairs)

    def last_frame(self, pair: int, fraction: int) -> int:
        """Index of the last query frame observed for `pair` at fraction number `fraction`."""
        return int(self._pairs[pair][4][fraction])

    def quality(self, weights) -> np.ndarray:
        """Alignment quality, shape (B, pairs, fractions), for weights of shape (B, K)."""
        return self.evaluate(weights)[0]

    def evaluate(self, weights, costs: bool = False) -> tuple[np.ndarray, ...]:
        """Quality and end frame (reference frame matched to the last observed frame), each
        of shape (B, pairs, fractions), for weights of shape (B, K); with `costs` also the
        accumulated cost D at the end cell (in the evaluator's precision)."""
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1:
            w = w[None, :]
        if w.ndim != 2 or w.shape[1] != self.n_joints:
            raise ValueError(
                f"weights: expected shape (batch, {self.n_joints}), got {np.shape(weights)}"
            )
        if not np.isfinite(w).all() or (w < 0).any():
            raise ValueError("weights: must be finite and non-negative")
        out = np.empty((w.shape[0], self.n_pairs, self.fractions.size))
        ends = np.empty((w.shape[0], self.n_pairs, self.fractions.size), dtype=np.int64)
        res = np.empty((LANES, self.fractions.size))
        res_ends = np.empty((LANES, self.fractions.size), dtype=np.int64)
        end_cost = np.empty(out.shape)
        res_cost = np.empty((LANES, self.fractions.size))
        dw = self.dtype.type(self.diagonal_weight)
        tiny = np.finfo(self.dtype).smallest_subnormal
        for start in range(0, w.shape[0], LANES):
            block = w[start:start + LANES]
            nb = block.shape[0]
            # padded lanes carry zero weights and are dropped
            wt = np.zeros((self.n_joints, LANES), dtype=self.dtype)
            wt[:, :nb] = block.T
            wsum = wt.sum(axis=0, dtype=np.float64).astype(self.dtype)
            for p, (q, r, ql, rl, rows, band) in enumerate(self._pairs):
                _pair_quality(q, r, ql, rl, wt, wsum, rows, dw, tiny, self.path_weighting,
                              self.ratio, self.open_end, self.end_mode, self._base, nb, band,
                              res, res_ends, res_cost)
                out[start:start + nb, p, :] = res[:nb]
                ends[start:start + nb, p, :] = res_ends[:nb]
                end_cost[start:start + nb, p, :] = res_cost[:nb]
        return (out, ends, end_cost) if costs else (out, ends)

    def error(self, weights) -> np.ndarray:
        """Summed alignment error ``sum(1 - quality)`` over pairs and fractions, shape (B,)."""
        return (1.0 - self.quality(weights)).sum(axis=(1, 2))
