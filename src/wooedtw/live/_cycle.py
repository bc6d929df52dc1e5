"""numba kernel of the repetition counter: one left-to-right pass over templates that repeat
back to back, with a state for "no repetition" (`wooedtw.live.counter`).

States: every template frame (template k, frame j) and one filler state per group (an
action). Each stream frame moves every path by exactly one step, so all paths ending at a
frame hold the same number of local costs and compare without normalising:

    D(t, k, j) = M(t, k, j) + min(D(t-1, k, j), D(t-1, k, j-q)), q = 1..max_skip
    D(t, k, 0) = M(t, k, 0) + min(D(t-1, k, 0), F(t-1, g), D(t-1, k', m_k' - 1))
    F(t, g)    = f_g        + min(F(t-1, g), D(t-1, k', m_k' - 1))

for the templates k' of k's group g; M the weighted local cost of the frame against the
template frame, f_g the filler's cost per frame. Leaving a template's last frame (to the
next repetition's first, or to the filler) completes a repetition: the path's count rises by
one and a node (end frame, start frame, previous node, the repetition's summed local cost,
its template) records it, so the repetitions of the best path are read back at any time
from its last node. Each state also carries its path's cost where its repetition began
(``sc``), so a repetition's own cost is the cost at its end less that.

The kernels here call nothing from other files, so numba's cache stays valid on its own.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _end_node(g, t, exit_s, st, nd, sc, d, tmpl_of, used, node_end, node_start, node_parent,
              node_cost, node_tmpl, n_nodes):
    """The node of group g's best repetition ending at the previous frame (state
    ``exit_s[g]``), made the first time a path leaves it this frame; returns the number
    of nodes."""
    if used[g] < 0:
        e = exit_s[g]
        node_end[n_nodes] = t - 1
        node_start[n_nodes] = st[e]
        node_parent[n_nodes] = nd[e]
        node_cost[n_nodes] = d[e] - sc[e]
        node_tmpl[n_nodes] = tmpl_of[e]
        used[g] = n_nodes
        n_nodes += 1
    return n_nodes


@njit(cache=True)
def count_step(frame, seen, prev, motion, t, refs, wts, wsum, tmpl_of, j_of, first_of,
               last_of, group_of, fill, max_skip, d, cnt, st, nd, sc, fd, fcnt, fnd, node_end,
               node_start, node_parent, node_cost, node_tmpl, n_nodes, acc, d2, cnt2, st2,
               nd2, sc2, used, exit_d, exit_s):
    """Advance every state by stream frame `t` (K, 4) (a channel NaN or of length zero
    not measured: ``seen[k]`` is set False); return the number of nodes.

    `refs` (K, 4, S) and `wts` (K, S) are the templates' frames and channel weights,
    state-minor for the sweep; `wsum[s]` the full weight of state s, `tmpl_of`, `j_of` its
    template and frame, `first_of` / `last_of` per template its first and last state,
    `group_of` per template its group, `fill` (G,) each group's filler cost this frame.
    `prev` (K, 4) holds each channel's last measured value (updated here) and
    ``motion[0]`` gets how far the stream moved since (chordal, the square root of the
    summed local costs of the channels measured in both).
    `d`, `cnt`, `st`, `nd`, `sc` (S,) and `fd`, `fcnt`, `fnd` (G,) are the states'
    accumulated costs, counts, repetition starts, last nodes and costs at the repetition's
    start, updated in place; `node_*` the nodes (capacity at least `n_nodes` + groups);
    `acc`, `d2`, `cnt2`, `st2`, `nd2`, `sc2` (S,) and `used`, `exit_d`, `exit_s` (G,)
    scratch."""
    n_ch = refs.shape[0]
    n_st = refs.shape[2]
    n_tm = first_of.shape[0]
    n_gr = fd.shape[0]
    for s in range(n_st):
        acc[s] = 0.0
        d2[s] = 0.0  # here: the weight of the channels measured
    any_seen = False
    moved = 0.0
    for k in range(n_ch):
        w, x, y, z = frame[k, 0], frame[k, 1], frame[k, 2], frame[k, 3]
        norm = w * w + x * x + y * y + z * z
        seen[k] = np.isfinite(norm) and norm > 0
        if not seen[k]:
            continue
        any_seen = True
        pn = prev[k, 0] * prev[k, 0] + prev[k, 1] * prev[k, 1] + prev[k, 2] * prev[k, 2] \
            + prev[k, 3] * prev[k, 3]
        if pn > 0:
            moved += 1.0 - abs(w * prev[k, 0] + x * prev[k, 1] + y * prev[k, 2]
                               + z * prev[k, 3])
        prev[k, 0], prev[k, 1], prev[k, 2], prev[k, 3] = w, x, y, z
        for s in range(n_st):
            dot = w * refs[k, 0, s] + x * refs[k, 1, s] + y * refs[k, 2, s] + z * refs[k, 3, s]
            acc[s] += wts[k, s] * (1.0 - abs(dot))
            d2[s] += wts[k, s]
    motion[0] = np.sqrt(max(moved, 0.0))
    for s in range(n_st):
        if any_seen and d2[s] > 0:
            acc[s] *= wsum[s] / d2[s]
        else:
            acc[s] = 0.0
    if t == 0:
        for s in range(n_st):
            d[s] = np.inf
            cnt[s] = 0
            st[s] = 0
            nd[s] = -1
            sc[s] = 0.0
        for k in range(n_tm):
            d[first_of[k]] = acc[first_of[k]]
        for g in range(n_gr):
            fd[g] = fill[g] if any_seen else 0.0
            fcnt[g] = 0
            fnd[g] = -1
        return n_nodes
    # each group's cheapest way out at the previous frame: the last frame of one of its
    # templates (the first such template on a tie), the same for every state it enters
    for g in range(n_gr):
        used[g] = -1
        exit_d[g] = np.inf
        exit_s[g] = -1
    for k in range(n_tm):
        g = group_of[k]
        if d[last_of[k]] < exit_d[g]:
            exit_d[g] = d[last_of[k]]
            exit_s[g] = last_of[k]
    for s in range(n_st):
        k = tmpl_of[s]
        j = j_of[s]
        best = d[s]
        bc = cnt[s]
        # held at a template's first frame, the repetition has not begun yet: its start
        # is the last frame there (a pose held before moving is not part of it)
        bs = t if j == 0 else st[s]
        bn = nd[s]
        bsc = sc[s]
        if j == 0:
            g = group_of[k]
            if fd[g] < best:
                best = fd[g]
                bc = fcnt[g]
                bs = t
                bn = fnd[g]
            if exit_d[g] < best:
                n_nodes = _end_node(g, t, exit_s, st, nd, sc, d, tmpl_of, used, node_end,
                                    node_start, node_parent, node_cost, node_tmpl, n_nodes)
                best = exit_d[g]
                bc = cnt[exit_s[g]] + 1
                bs = t
                bn = used[g]
            bsc = best
        else:
            for q in range(1, max_skip + 1):
                if j - q < 0:
                    break
                if d[s - q] < best:
                    best = d[s - q]
                    bc = cnt[s - q]
                    bs = st[s - q]
                    bn = nd[s - q]
                    bsc = sc[s - q]
        d2[s] = best + acc[s]
        cnt2[s] = bc
        st2[s] = bs
        nd2[s] = bn
        sc2[s] = bsc
    for g in range(n_gr):
        best = fd[g]
        bc = fcnt[g]
        bn = fnd[g]
        if exit_d[g] < best:
            n_nodes = _end_node(g, t, exit_s, st, nd, sc, d, tmpl_of, used, node_end,
                                node_start, node_parent, node_cost, node_tmpl, n_nodes)
            best = exit_d[g]
            bc = cnt[exit_s[g]] + 1
            bn = used[g]
        fd[g] = best + (fill[g] if any_seen else 0.0)
        fcnt[g] = bc
        fnd[g] = bn
    for s in range(n_st):
        d[s] = d2[s]
        cnt[s] = cnt2[s]
        st[s] = st2[s]
        nd[s] = nd2[s]
        sc[s] = sc2[s]
    return n_nodes


@njit(cache=True)
def groups_best(d, cnt, fd, fcnt, tmpl_of, group_of, state, cost, count):
    """Every group's best state now into `state` (-1 the filler), `cost` and `count`."""
    for g in range(fd.shape[0]):
        state[g] = -1
        cost[g] = fd[g]
        count[g] = fcnt[g]
    for s in range(d.shape[0]):
        g = group_of[tmpl_of[s]]
        if d[s] < cost[g]:
            cost[g] = d[s]
            state[g] = s
            count[g] = cnt[s]
