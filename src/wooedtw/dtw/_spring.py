"""numba kernel of subsequence DTW with a free start (SPRING), several templates at once.

SPRING (Sakurai, Faloutsos, Yamamuro 2007) aligns a template of m frames with every
stretch of a stream that ends at the newest frame t, in O(m K) per frame: for template
frame j, D(t, j) is the smallest accumulated cost of a path that starts at any stream frame
s <= t on template frame 0 and ends at (t, j):

    D(t, 0) = M(t, 0)                       (a path may start at every frame)
    D(t, j) = M(t, j) + min(D(t-1, j-1), D(t-1, j), D(t, j-1))

with ties to the diagonal, then (t-1, j), then (t, j-1). S(t, j) is the path's start
frame and A(t, j) the stream frame at which it reached template frame `first_j` (-1 before
it). The monitor judges a path by its relative cost: D(t, j) over what a person standing
still at rest would cost against template frames 0..j.

Where the movement begins is read from A, not S: over a stretch of standing still, the
template's own rest frames cost next to nothing against any stream frame, so S is decided
by rounding noise and may lie anywhere in the idle before; the frame at which the path
reaches a template frame well into the movement is well defined.

The kernels here call nothing from other files, so numba's cache stays valid on its own.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: the ratio test's looseness before the division decides (far above float64's rounding)
SLACK = 1.0 + 1e-9


@njit(cache=True, inline="always")
def _cell(up_d, up_r, up_s, diag_d, diag_r, diag_s, left_d, left_r, left_s, cost):
    """One cell of the recursion: the cheapest of (t-1, j) `up`, (t-1, j-1) `diag` and
    (t, j-1) `left` (D, A, S each; ties to the diagonal, then up), plus the local
    `cost`; returns the cell's D, A, S and whether the left step won. Selects, not
    branches: which predecessor wins is data-dependent and a mispredicted branch costs
    more than the whole cell."""
    up = up_d < diag_d
    best_d = up_d if up else diag_d
    best_r = up_r if up else diag_r
    best_s = up_s if up else diag_s
    left = left_d < best_d
    best_d = left_d if left else best_d
    best_r = left_r if left else best_r
    best_s = left_s if left else best_s
    return best_d + cost, best_r, best_s, left


@njit(cache=True, error_model="numpy")
def step_all(frame, t, after, onset_after, refs, wsums, offsets, still, acc, d, reach, start,
             first_j, best_j, best_cost, end_cost, seen, joint_w, factor, low, limit, live):
    """Advance the SPRING states of every template variant by stream frame `t`; return
    the variant whose best relative cost is lowest among those at or below their
    threshold `factor[v]` (-1 if none), and set ``low[0]`` to the lowest of all.

    Variant v owns columns ``offsets[v]:offsets[v + 1]`` of the weighted joint-major
    templates `refs` (K, 4, M; float64, or float32 to halve the memory swept per frame,
    the cost still summed in float64) and of the states `d`, `reach`, `start` (M,) (D, A,
    S of the module docstring); `acc` (M,) is scratch. `still[j]` is what a person
    standing at rest would cost against template frames 0..j. For each variant,
    `best_j[v]` / `best_cost[v]` receive the template frame >= `first_j[v]` whose path
    (starting after stream frame `onset_after`, at least `after`) has the smallest
    relative cost ``D(t, j) / still[j]``, and that ratio (-1 / inf if none);
    `end_cost[v]` the relative cost of the complete match ending at t (inf if it starts
    at or before `after`).

    Joints with ``seen[k]`` False (not measured in this frame) leave the cost; the rest
    are scaled up to the variant's full weight (`joint_w` (V, K), its joint weights), so
    costs stay comparable with the yardstick `still`. The arguments after `onset_after` are
    the same arrays on every call (a caller can bind them once).

    Each variant's recursion runs in three stretches, so the cells of each do only their
    own work (the recursion is a chain of dependent cells, bound by instructions per
    cell): before `first_j` no path has reached the onset frame (A stays -1, no ratio
    counts), the onset frame itself (where A is set), and after it (A carried, ratios
    compared).

    Pruning: a cell whose D exceeds `limit[v]` is dead (no path through it can come back
    below the limit: D never falls along a path); the recursion of variant v runs over
    the cells a live cell of the previous frame reaches (its first ``live[v] + 1``) and on
    while a path running ahead within this frame stays alive, and dead cells after the
    last live one are set to inf. Every D, A and S at or below the limit, and every ratio
    reported that the limit's ratio bounds, are those of the full recursion; with `limit`
    inf (no pruning) the state is the full recursion's bit for bit."""
    k_joints = refs.shape[0]
    n = refs.shape[2]
    n_seen = 0
    for kk in range(k_joints):
        n_seen += 1 if seen[kk] else 0
    for j in range(n):
        acc[j] = 0.0
    for kk in range(k_joints):  # joint by joint: contiguous, vectorised sweeps
        if not seen[kk]:
            continue
        w, x, y, z = frame[kk, 0], frame[kk, 1], frame[kk, 2], frame[kk, 3]
        r0, r1, r2, r3 = refs[kk, 0], refs[kk, 1], refs[kk, 2], refs[kk, 3]
        for j in range(n):
            acc[j] += abs(w * r0[j] + x * r1[j] + y * r2[j] + z * r3[j])
    for v in range(offsets.shape[0] - 1):
        a = offsets[v]
        b = offsets[v + 1]
        wsum = wsums[v]
        scale = 1.0
        if n_seen < k_joints:  # the measured joints' share of the weight, scaled to all
            for kk in range(k_joints):
                if not seen[kk]:
                    wsum -= joint_w[v, kk]
            scale = wsums[v] / wsum if wsum > 1e-12 else 0.0
        fj = first_j[v]
        lim = limit[v]
        e = a + min(b - a, live[v] + 1)  # the cells a live cell of the last frame reaches
        diag_d, diag_r, diag_s = d[a], reach[a], start[a]  # (t-1, first frame)
        # a path may start at every frame
        left_d, left_r, left_s = max(wsum - acc[a], 0.0) * scale, (t if fj == 0 else -1), t
        d[a], reach[a], start[a] = left_d, left_r, left_s
        bj = -1
        bc = np.inf
        if fj == 0 and left_s > onset_after:
            bj, bc = 0, left_d / still[a]
        for j in range(a + 1, min(a + fj, e)):  # before the onset frame: A is -1
            up_d, up_s = d[j], start[j]
            left_d, _, left_s, _ = _cell(up_d, -1, up_s, diag_d, -1, diag_s, left_d, -1,
                                         left_s, max(wsum - acc[j], 0.0) * scale)
            diag_d, diag_s = up_d, up_s
            d[j], start[j] = left_d, left_s
        if 0 < fj < e - a:  # the onset frame: a path entering it from j - 1 reaches it now
            j = a + fj
            up_d, up_r, up_s = d[j], reach[j], start[j]
            left_d, left_r, left_s, left = _cell(up_d, up_r, up_s, diag_d, diag_r, diag_s,
                                                 left_d, left_r, left_s,
                                                 max(wsum - acc[j], 0.0) * scale)
            left_r = t if left or up_d >= diag_d else left_r
            diag_d, diag_r, diag_s = up_d, up_r, up_s
            d[j], reach[j], start[j] = left_d, left_r, left_s
            mean = left_d / still[j]
            if left_s > onset_after and mean < bc:
                bj, bc = fj, mean
        for j in range(a + fj + 1, e):  # after it: A carried along the path
            up_d, up_r, up_s = d[j], reach[j], start[j]  # (t-1, j)
            left_d, left_r, left_s, _ = _cell(up_d, up_r, up_s, diag_d, diag_r, diag_s,
                                              left_d, left_r, left_s,
                                              max(wsum - acc[j], 0.0) * scale)
            diag_d, diag_r, diag_s = up_d, up_r, up_s
            d[j], reach[j], start[j] = left_d, left_r, left_s
            # against standing still, not per path cell: a long cheap stretch at rest
            # must not dilute a stream frame that sprints through the movement. The
            # quotient only where it can be lower: a division in every cell costs more
            # than the rest of it, and the test (looser than the quotient's rounding by
            # 1e-9) passes wherever the quotient would be lower, so the result is the same
            if left_d <= bc * still[j] * SLACK and left_s > onset_after:
                mean = left_d / still[j]
                if mean < bc:
                    bc = mean
                    bj = j - a
        # beyond them only a path running ahead within this frame (left steps), while it
        # is alive: every cell there was dead (inf) the frame before
        j = e
        while j < b and left_d <= lim:
            left_d = left_d + max(wsum - acc[j], 0.0) * scale
            left_r = t if j - a == fj else left_r
            d[j], reach[j], start[j] = left_d, left_r, left_s
            mean = left_d / still[j]
            if j - a >= fj and left_s > onset_after and mean < bc:
                bj, bc = j - a, mean
            j += 1
        hi = j - 1  # the last live cell; the dead ones after it are inf from now on
        while hi >= a and d[hi] > lim:
            d[hi] = np.inf
            hi -= 1
        live[v] = hi + 1 - a
        best_j[v] = bj
        best_cost[v] = bc
        end_cost[v] = d[b - 1] / still[b - 1] if start[b - 1] > after else np.inf
    chosen = -1
    lowest = np.inf
    for v in range(offsets.shape[0] - 1):
        if best_cost[v] <= factor[v] and (chosen < 0 or best_cost[v] < best_cost[chosen]):
            chosen = v
        lowest = min(lowest, best_cost[v])
    low[0] = lowest
    return chosen
