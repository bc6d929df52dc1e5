"""Numba kernels of the alignment recursions (float64, exact; one row at a time).

Layout chosen for the hot loop: the reference is stored joint-major, ``(K, 4, m)``, so the
cost row is K x 4 contiguous sweeps over the reference frames, which LLVM vectorises.
The reference is stored pre-multiplied by the joint weights (``w_d r_d``), so the weights
cost nothing per cell: ``M(j) = sum_d w_d - sum_d |q_d . (w_d r_d,j)|`` (weights >= 0).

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
    # two joints per sweep: half the accumulator traffic, and pairwise sums keep the
    # dependency chains short (about 15 % faster than one joint per sweep)
    d = 0
    while d + 1 < k_joints:
        r0, r1, r2, r3 = ref[d, 0], ref[d, 1], ref[d, 2], ref[d, 3]
        s0, s1, s2, s3 = ref[d + 1, 0], ref[d + 1, 1], ref[d + 1, 2], ref[d + 1, 3]
        a, b, c, e = qw[d, 0], qw[d, 1], qw[d, 2], qw[d, 3]
        a2, b2, c2, e2 = qw[d + 1, 0], qw[d + 1, 1], qw[d + 1, 2], qw[d + 1, 3]
        for j in range(m):
            acc[j] += abs(fma(b, r1[j], a * r0[j]) + fma(e, r3[j], c * r2[j])) + abs(
                fma(b2, s1[j], a2 * s0[j]) + fma(e2, s3[j], c2 * s2[j]))
        d += 2
    if d < k_joints:
        r0, r1, r2, r3 = ref[d, 0], ref[d, 1], ref[d, 2], ref[d, 3]
        a, b, c, e = qw[d, 0], qw[d, 1], qw[d, 2], qw[d, 3]
        for j in range(m):
            acc[j] += abs(fma(b, r1[j], a * r0[j]) + fma(e, r3[j], c * r2[j]))
    for j in range(m):
        # Rounding can push |q.r| a hair above 1: costs stay non-negative.
        out[j] = max(wsum - acc[j], 0.0)


@njit(cache=True)
def band_limits(i, m, band):
    """First and last reference frame the band allows for query row ``i``: ``band`` is
    (lo_slope, hi_slope, width) from `alignment.Band.kernel_args`, a negative width for no
    band (all frames)."""
    if band[2] < 0.0:
        return 0, m - 1
    lo = min(m - 1, max(0, int(np.ceil(band[0] * i - band[2]))))
    hi = min(m - 1, int(np.floor(band[1] * i + band[2])))
    return lo, hi


@njit(cache=True)
def mask_row(cost, i, band):
    """Infinite local cost outside the band's window of row ``i``: no path enters those
    cells (an infinite candidate never wins a comparison), so the recursion is the
    band-limited one, exactly."""
    m = cost.shape[0]
    lo, hi = band_limits(i, m, band)
    for j in range(lo):
        cost[j] = np.inf
    for j in range(hi + 1, m):
        cost[j] = np.inf


@njit(cache=True)
def normalise_frame(frame, out):
    """Normalise one frame (K, 4) into ``out``.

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
        f = 1.0 / norm
        for c in range(4):
            out[d, c] = frame[d, c] * f
    return 0


@njit(cache=True)
def ratio_argmin(d_row, l_row):
    """First reference frame with the smallest D / L: the open-end choice with path-length
    weighting. Four interleaved running minima (cross-multiplied, values carried in
    registers) keep the compare-select chains short; within a chain the earlier frame wins
    ties, and the chains are merged by value, then by frame, so the result is what a plain
    scan gives."""
    m = d_row.shape[0]
    d0 = d1 = d2 = d3 = d_row[0]
    l0 = l1 = l2 = l3 = l_row[0]
    j0 = j1 = j2 = j3 = 0
    k = 1
    while k + 4 <= m:
        x = d_row[k]
        y = l_row[k]
        t = x * l0 < d0 * y
        d0 = x if t else d0
        l0 = y if t else l0
        j0 = k if t else j0
        x = d_row[k + 1]
        y = l_row[k + 1]
        t = x * l1 < d1 * y
        d1 = x if t else d1
        l1 = y if t else l1
        j1 = k + 1 if t else j1
        x = d_row[k + 2]
        y = l_row[k + 2]
        t = x * l2 < d2 * y
        d2 = x if t else d2
        l2 = y if t else l2
        j2 = k + 2 if t else j2
        x = d_row[k + 3]
        y = l_row[k + 3]
        t = x * l3 < d3 * y
        d3 = x if t else d3
        l3 = y if t else l3
        j3 = k + 3 if t else j3
        k += 4
    while k < m:
        x = d_row[k]
        y = l_row[k]
        if x * l0 < d0 * y:
            d0, l0, j0 = x, y, k
        k += 1
    for dc, lc, jc in ((d1, l1, j1), (d2, l2, j2), (d3, l3, j3)):
        a = dc * l0
        b = d0 * lc
        if a < b or (a == b and jc < j0):
            d0, l0, j0 = dc, lc, jc
    return j0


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
        for j in range(1, m):  # branch-free, so that it vectorises
            dd = d_prev[j - 1]
            ld = l_prev[j - 1]
            dl = d_cur[j - 1]
            ll = l_cur[j - 1]
            t_l = dl * ld < dd * ll
            rd = dl if t_l else dd
            rl = ll if t_l else ld
            t_u = d_prev[j] * rl < rd * l_prev[j]
            code = UP if t_u else (LEFT if t_l else DIAG)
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
def backtrace(step, i, j, shift):
    """The path from (0, 0) to (i, j), (P, 2), following the codes in bits ``shift`` ..
    ``shift + 1`` back from (i, j). It is written from its end backwards into a buffer
    of the longest possible length, which spares a reversal and a copy, and allocated
    here rather than by the caller, which spares a call into NumPy (together about 3 us
    from Python)."""
    path = np.empty((i + j + 1, 2), dtype=np.int64)
    p = i + j
    while True:
        path[p, 0] = i
        path[p, 1] = j
        if i == 0 and j == 0:
            break
        p -= 1
        s = (step[i, j] >> shift) & 3
        if s == DIAG:
            i -= 1
            j -= 1
        elif s == LEFT:
            j -= 1
        else:
            i -= 1
    return path[p:]


#: bit offset of the codes each backtrace rule follows: the forward choices ("steps") or
#: the paper's smallest-D / L predecessor ("ratio", stored with path weighting)
SHIFT = {"steps": 0, "ratio": 2}


@njit(cache=True)
def forward(query, wsum, ref, d, length, step, diag_w, plw, scratch, qw, band):
    """Rows 0 .. n-1 of D, L and step for a whole (checked) query; returns the open-end
    choice of the last row."""
    best = 0
    for i in range(query.shape[0]):
        normalise_frame(query[i], qw)
        cost_row(qw, wsum, ref, scratch[0], scratch[0])
        if band[2] >= 0.0:
            mask_row(scratch[0], i, band)
        prev = i - 1 if i > 0 else 0
        best = dp_row(scratch[0], d[prev], length[prev], d[i], length[i], step[i], i == 0,
                      diag_w, plw, scratch[1], scratch[2], scratch[3])
    return best


@njit(cache=True)
def cost_matrix(query, wsum, ref, out, qw):
    for i in range(query.shape[0]):
        normalise_frame(query[i], qw)
        cost_row(qw, wsum, ref, out[i], out[i])


@njit(cache=True)
def push(frame, ref, rows, work, step, est, wsum, diag_w, plw, band, i):
    """Append query row ``i``: O(m K) work whatever ``i`` is. ``rows`` (8, m) holds D
    (rows 0, 1) and L (rows 2, 3) of the newest two query rows, row ``i`` in slot
    ``i % 2``, then four rows of scratch; ``work`` (4 K + m), in the reference's
    precision, holds the normalised frame and the cost accumulator. (Few arguments: each
    array costs about 70 ns to pass from Python.)
    Returns the open-end estimate for this frame (also stored in ``est[i]``), or a negative
    code from `normalise_frame` for bad input."""
    k4 = 4 * ref.shape[0]
    qw = work[:k4].reshape(ref.shape[0], 4)
    status = normalise_frame(frame, qw)
    if status < 0:
        return status
    cost_row(qw, wsum, ref, work[k4:], rows[4])
    if band[2] >= 0.0:
        mask_row(rows[4], i, band)
    cur = i & 1
    prev = cur ^ 1
    best = dp_row(rows[4], rows[prev], rows[2 + prev], rows[cur], rows[2 + cur], step[i],
                  i == 0, diag_w, plw, rows[5], rows[6], rows[7])
    est[i] = best
    return best
