"""Numba kernels of the alignment recursions (float64, exact; one row at a time).

Layout chosen for the hot loop: the reference is stored joint-major, ``(K, 4, m)``, so the
cost row is K x 4 contiguous sweeps over the reference frames, which LLVM vectorises.
The query frame arrives pre-multiplied by the joint weights (``w_d q_d``), so the weight
costs nothing per cell: ``M(j) = sum_d w_d - sum_d |(w_d q_d) . r_d,j|`` (weights >= 0).

The batch kernel (`align` over all rows) and the online kernel (`OnlineAligner.push`) call
the same row functions, so online results equal batch results bit for bit.

Step codes stored per cell: 0 diagonal (i-1, j-1), 1 left (i, j-1), 2 up (i-1, j); bits
0-1 hold the forward choice, bits 2-3 (path weighting only) the paper's backtrace step.
Ties are broken in that order, as dtw-python's ``symmetric1`` does.

Path-length weighting compares the candidates of the recursion and of the paper's backtrace
and the open-end choice by cross-multiplication (``a / la < b / lb  <=>  a * lb < b * la``,
L > 0), which keeps divisions off the serial dependency chains.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._fma import fma

DIAG, LEFT, UP = 0, 1, 2
_TINY = 5e-324  # smallest positive subnormal float64


@njit(cache=True)
def cost_row(qw, wsum, ref, acc, out):
    """Local cost of one weighted query frame ``qw`` (K, 4) to every reference frame.

    ``acc`` accumulates in the reference's precision (``acc`` may be ``out`` for float64);
    ``out`` receives the float64 cost.
    """
    k_joints = ref.shape[0]
    m = ref.shape[2]
    for j in range(m):
        acc[j] = 0.0
    for d in range(k_joints):
        a = qw[d, 0]
        b = qw[d, 1]
        c = qw[d, 2]
        e = qw[d, 3]
        r0 = ref[d, 0]
        r1 = ref[d, 1]
        r2 = ref[d, 2]
        r3 = ref[d, 3]
        for j in range(m):
            acc[j] += abs(fma(e, r3[j], fma(c, r2[j], fma(b, r1[j], a * r0[j]))))
    for j in range(m):
        # Rounding can push |q.r| a hair above 1: costs stay non-negative.
        out[j] = max(wsum - acc[j], 0.0)


@njit(cache=True)
def weigh_frame(frame, weights, out):
    """Normalise one frame (K, 4) and scale each joint by its weight into ``out``.

    Returns 0, or -1 if the frame holds NaN/inf, or -2 for a zero-length quaternion
    (validation inside the kernel keeps `OnlineAligner.push` cheap).
    """
    for d in range(frame.shape[0]):
        s = 0.0
        for c in range(4):
            v = frame[d, c]
            if not np.isfinite(v):
                return -1
            s += v * v
        norm = np.sqrt(s)
        if norm < 1e-8:
            return -2
        f = weights[d] / norm
        for c in range(4):
            out[d, c] = frame[d, c] * f
    return 0


@njit(cache=True, inline="always")
def _less(d, length, a, b):
    """D / L of cell a is below that of cell b (cross-multiplied), or equal with a < b."""
    x = d[a] * length[b]
    y = d[b] * length[a]
    return (x < y) | ((x == y) & (a < b))


@njit(cache=True)
def ratio_argmin(d_row, l_row):
    """First reference frame with the smallest D / L: the open-end choice with path-length
    weighting. Four interleaved running minima keep the compare-select chains short; the
    first frame wins ties, as a plain scan would give."""
    m = d_row.shape[0]
    b0 = 0
    b1 = min(1, m - 1)
    b2 = min(2, m - 1)
    b3 = min(3, m - 1)
    k = 4
    while k + 4 <= m:
        b0 = k if _less(d_row, l_row, k, b0) else b0
        b1 = k + 1 if _less(d_row, l_row, k + 1, b1) else b1
        b2 = k + 2 if _less(d_row, l_row, k + 2, b2) else b2
        b3 = k + 3 if _less(d_row, l_row, k + 3, b3) else b3
        k += 4
    while k < m:
        b0 = k if _less(d_row, l_row, k, b0) else b0
        k += 1
    best = b0
    best = b1 if _less(d_row, l_row, b1, best) else best
    best = b2 if _less(d_row, l_row, b2, best) else best
    best = b3 if _less(d_row, l_row, b3, best) else best
    return best


@njit(cache=True)
def dp_row(cost, d_prev, l_prev, d_cur, l_cur, step, first, diag_w, plw, best_c, best_l,
           tie):
    """Fill one row of the accumulated cost D, path length L and step code.

    Returns the open-end choice of the row: the reference frame with the smallest D (or
    D / L with path weighting), the first on ties. ``best_c``, ``best_l``, ``tie`` are
    scratch: the better of the two candidates from the previous row is chosen in a first,
    vectorisable pass, so only the comparison with the left neighbour stays on the serial
    chain; the D / L minimum is a third pass (`ratio_argmin`).
    """
    m = cost.shape[0]
    if first:
        d_cur[0] = cost[0]
        l_cur[0] = 1.0
        step[0] = DIAG
        for j in range(1, m):
            d_cur[j] = d_cur[j - 1] + cost[j]
            l_cur[j] = j + 1.0
            step[j] = LEFT
    else:
        d_cur[0] = d_prev[0] + cost[0]
        l_cur[0] = l_prev[0] + 1.0
        step[0] = UP
    dc = d_cur[0]
    lc = l_cur[0]
    bd = dc
    best = 0
    if first:
        if plw:
            for j in range(1, m):
                step[j] |= LEFT << 2
            return ratio_argmin(d_cur, l_cur)
        return 0  # D grows along the first row: the first frame is the first minimum
    if plw:
        for j in range(1, m):
            cd = d_prev[j - 1] + diag_w * cost[j]
            ld = l_prev[j - 1] + 1.0
            cu = d_prev[j] + cost[j]
            lu = l_prev[j] + 1.0
            take_d = cd * lu <= cu * ld
            best_c[j] = cd if take_d else cu
            best_l[j] = ld if take_d else lu
            step[j] = DIAG if take_d else UP
            # The left step wins a tie against up, not against the diagonal. As the sign
            # of a rounded difference is exact, "a <= b" is "a - b < smallest subnormal".
            tie[j] = 0.0 if take_d else _TINY
        for j in range(1, m):
            cl = dc + cost[j]
            ll = lc + 1.0
            cp = best_c[j]
            lp = best_l[j]
            # cl / ll against cp / lp, cross-multiplied
            take_l = cl * lp - cp * ll < tie[j]
            dc = cl if take_l else cp
            lc = ll if take_l else lp
            d_cur[j] = dc
            l_cur[j] = lc
            step[j] = LEFT if take_l else step[j]
        # The paper's backtrace step from each cell (smallest D / L predecessor), stored in
        # bits 2-3 so that a backtrace reads one byte per step instead of D and L of three
        # cells (which, cold in cache after many pushes, cost ~100 ns a step).
        step[0] |= UP << 2
        for j in range(1, m):
            code = DIAG
            rd = d_prev[j - 1]
            rl = l_prev[j - 1]
            if d_cur[j - 1] * rl < rd * l_cur[j - 1]:
                code = LEFT
                rd = d_cur[j - 1]
                rl = l_cur[j - 1]
            if d_prev[j] * rl < rd * l_prev[j]:
                code = UP
            step[j] |= code << 2
        # a running D / L minimum here would be a second serial chain: a pass of its own
        return ratio_argmin(d_cur, l_cur)
    else:
        for j in range(1, m):
            cd = d_prev[j - 1] + diag_w * cost[j]
            cu = d_prev[j] + cost[j]
            take_d = cd <= cu
            best_c[j] = cd if take_d else cu
            step[j] = DIAG if take_d else UP
        for j in range(1, m):
            cl = dc + cost[j]
            cp = best_c[j]
            # On a tie D is the same either way: only the step code needs the tie rule,
            # and it stays off the serial chain.
            dc = cl if cl < cp else cp
            d_cur[j] = dc
            sj = step[j]
            step[j] = LEFT if (cl < cp) | ((cl == cp) & (sj == UP)) else sj
            better = dc < bd
            best = j if better else best
            bd = dc if better else bd
    return best


@njit(cache=True)
def backtrace_steps(step, i, j):
    """Follow the stored forward choices from (i, j) back to (0, 0)."""
    path = np.empty((i + j + 1, 2), dtype=np.int64)
    p = 0
    while True:
        path[p, 0] = i
        path[p, 1] = j
        p += 1
        if i == 0 and j == 0:
            break
        s = step[i, j] & 3
        if s == DIAG:
            i -= 1
            j -= 1
        elif s == LEFT:
            j -= 1
        else:
            i -= 1
    return path[:p][::-1].copy()


@njit(cache=True)
def backtrace_ratio(step, i, j):
    """The paper's backtrace: step to the predecessor with the smallest D / L (the codes
    `dp_row` stored in bits 2-3 with path weighting)."""
    path = np.empty((i + j + 1, 2), dtype=np.int64)
    p = 0
    while True:
        path[p, 0] = i
        path[p, 1] = j
        p += 1
        if i == 0 and j == 0:
            break
        s = step[i, j] >> 2
        if s == DIAG:
            i -= 1
            j -= 1
        elif s == LEFT:
            j -= 1
        else:
            i -= 1
    return path[:p][::-1].copy()


@njit(cache=True)
def forward(query, weights, wsum, ref, d, length, step, diag_w, plw, scratch, qw):
    """Rows 0 .. n-1 of D, L and step for a whole (checked) query; returns the open-end
    choice of the last row."""
    best = 0
    for i in range(query.shape[0]):
        weigh_frame(query[i], weights, qw)
        cost_row(qw, wsum, ref, scratch[0], scratch[0])
        prev = i - 1 if i > 0 else 0
        best = dp_row(scratch[0], d[prev], length[prev], d[i], length[i], step[i], i == 0,
                      diag_w, plw, scratch[1], scratch[2], scratch[3])
    return best


@njit(cache=True)
def cost_matrix(query, weights, wsum, ref, out, qw):
    for i in range(query.shape[0]):
        weigh_frame(query[i], weights, qw)
        cost_row(qw, wsum, ref, out[i], out[i])


@njit(cache=True)
def push(frame, weights, wsum, ref, d, length, step, i, diag_w, plw, scratch, qw, acc):
    """Append query row ``i``: O(m K) work whatever ``i`` is. Returns the open-end
    estimate for this frame, or a negative code from `weigh_frame` for bad input.
    ``qw`` and ``acc`` are scratch in the reference's precision."""
    status = weigh_frame(frame, weights, qw)
    if status < 0:
        return status
    cost_row(qw, wsum, ref, acc, scratch[0])
    prev = i - 1 if i > 0 else 0
    return dp_row(scratch[0], d[prev], length[prev], d[i], length[i], step[i], i == 0,
                  diag_w, plw, scratch[1], scratch[2], scratch[3])
