"""The paper's recursions written plainly, cell by cell, to check the kernels against.

Nothing here is fast or clever: indices run from 0, D and L are padded with an extra row and
column (infinite, except 0 at the origin), ratios are real divisions.
"""

import numpy as np


def local_cost(q, r, w=None):
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    r = r / np.linalg.norm(r, axis=-1, keepdims=True)
    w = np.ones(q.shape[1]) if w is None else np.asarray(w, float)
    n, m = len(q), len(r)
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(m):
            out[i, j] = sum(
                w[d] * (1 - abs(float(np.dot(q[i, d], r[j, d])))) for d in range(q.shape[1])
            )
    return out


# predecessor offsets in tie order: diagonal, reference step (i, j-1), query step (i-1, j)
STEPS = ((1, 1), (0, 1), (1, 0))


def accumulate(cost, diagonal_weight=1.0, path_weighting=False, window=None):
    """D, L and the forward choice for every cell (padded arrays are internal); with
    `window` (i -> (lo, hi)) only the cells lo <= j <= hi of row i are filled, the others
    stay infinite."""
    n, m = cost.shape
    D = np.full((n + 1, m + 1), np.inf)
    L = np.zeros((n + 1, m + 1))
    D[0, 0] = 0.0
    choice = np.zeros((n, m), dtype=int)
    for i in range(n):
        lo, hi = window(i) if window is not None else (0, m - 1)
        for j in range(lo, hi + 1):
            best = None
            for s, (di, dj) in enumerate(STEPS):
                pd, pl = D[i + 1 - di, j + 1 - dj], L[i + 1 - di, j + 1 - dj]
                if not np.isfinite(pd):
                    continue
                c = cost[i, j] * (diagonal_weight if s == 0 and (i, j) != (0, 0) else 1.0)
                score = (pd + c) / (pl + 1) if path_weighting else pd + c
                if best is None or score < best[0]:
                    best = (score, pd + c, pl + 1, s)
            D[i + 1, j + 1], L[i + 1, j + 1], choice[i, j] = best[1], best[2], best[3]
    return D[1:, 1:], L[1:, 1:], choice


def backtrace(D, L, choice, i, j, rule):
    """rule 'steps': follow the forward choices; 'ratio': smallest D / L predecessor."""
    path = [(i, j)]
    while (i, j) != (0, 0):
        if rule == "steps":
            di, dj = STEPS[choice[i, j]]
        else:
            cands = [
                (D[i - di, j - dj] / L[i - di, j - dj], (di, dj))
                for di, dj in STEPS
                if i - di >= 0 and j - dj >= 0
            ]
            best = min(cands, key=lambda c: c[0])[0]
            di, dj = next(s for r, s in cands if r == best)
        i, j = i - di, j - dj
        path.append((i, j))
    return np.array(path[::-1])


def align(cost, open_end=True, path_weighting=False, diagonal_weight=1.0, rule="ratio"):
    """(path, end, cost at the end) for a cost matrix."""
    D, L, choice = accumulate(cost, diagonal_weight, path_weighting)
    n, m = cost.shape
    last = D[n - 1] / L[n - 1] if path_weighting else D[n - 1]
    end = int(np.argmin(last)) if open_end else m - 1
    path = backtrace(D, L, choice, n - 1, end, rule if path_weighting else "steps")
    return path, end, D[n - 1, end]


def band_window(i, m, typical, speed, width):
    """The band's reference frames for query frame i, from `wooedtw.Band`'s formula."""
    a = m / (typical * speed)
    b = m * speed / typical
    w = max(width * m, b + 1)
    lo = min(m - 1, max(0, int(np.ceil(a * i - w))))
    hi = min(m - 1, int(np.floor(b * i + w)))
    return lo, hi


def align_in_band(cost, window, path_weighting=False, rule="ratio"):
    """Open-end alignment over only the cells (i, j) with window(i)[0] <= j <= window(i)[1]:
    (path, end, D at the end)."""
    D, L, choice = accumulate(cost, 1.0, path_weighting, window)
    n = cost.shape[0]
    last = D[n - 1] / L[n - 1] if path_weighting else D[n - 1]
    end = int(np.argmin(last))
    path = backtrace(D, L, choice, n - 1, end, rule if path_weighting else "steps")
    return path, end, D[n - 1, end]


def spring(cost, first_j=0):
    """Subsequence DTW with a free start (SPRING), cell by cell, on a cost matrix (n, m):
    D(t, j), the start S(t, j) and the stream frame A(t, j) at which the path reached
    template frame `first_j` (-1 before). D(t, 0) = M(t, 0) (a path starts at every frame);
    D(t, j) = M(t, j) + min of D(t-1, j-1), D(t-1, j), D(t, j-1), ties in that order."""
    n, m = cost.shape
    D = np.full((n, m), np.inf)
    S = np.zeros((n, m), dtype=int)
    A = np.full((n, m), -1)
    for t in range(n):
        D[t, 0], S[t, 0], A[t, 0] = cost[t, 0], t, (t if first_j == 0 else -1)
        for j in range(1, m):
            cands = []
            if t > 0:
                cands.append((D[t - 1, j - 1], S[t - 1, j - 1], A[t - 1, j - 1], True))
                cands.append((D[t - 1, j], S[t - 1, j], A[t - 1, j], False))
            cands.append((D[t, j - 1], S[t, j - 1], A[t, j - 1], True))
            best = cands[0]
            for c in cands[1:]:  # strictly smaller only: earlier candidates win ties
                if c[0] < best[0]:
                    best = c
            D[t, j], S[t, j] = best[0] + cost[t, j], best[1]
            # a path entering template frame first_j from frame first_j - 1 reaches it now
            A[t, j] = t if (j == first_j and best[3]) else best[2]
    return D, S, A
