"""Subsequence DTW with a free start (`wooedtw.dtw.Spring`, `subsequence`) against the plain
recursion of `naive.spring` and against offline DTW over every start."""

import naive
import numpy as np
import pytest
from conftest import random_rotations, smooth_motion
from hypothesis import given, settings
from hypothesis import strategies as st

import wooedtw
from wooedtw.dtw import Spring, best_matches, subsequence


def pushed(sp, stream):
    """Push every frame; per frame (end ratio, start, reach) of each template's complete
    match, the chosen template, best frames and ratios, and the lowest ratio."""
    out = []
    for f in stream:
        chosen = sp.push(np.ascontiguousarray(f))
        out.append((sp.end_ratio.copy(), [sp.started(v, m - 1) for v, m in
                                          enumerate(sp.lengths)],
                    [sp.reached(v, m - 1) for v, m in enumerate(sp.lengths)], chosen,
                    sp.best_frame.copy(), sp.best_ratio.copy(), sp.lowest))
    return out


@pytest.mark.parametrize(("n", "m", "fj"), [(25, 8, 0), (12, 12, 5), (6, 15, 14), (1, 4, 3)])
def test_spring_equals_the_plain_recursion(rng, n, m, fj):
    stream = smooth_motion(rng, n, 3)
    template = smooth_motion(rng, m, 3)
    w = rng.uniform(0.2, 2.0, 3)
    D, S, A = naive.spring(naive.local_cost(stream, template, w), fj)
    sp = Spring([template], [w], first_frames=[fj])
    for t, f in enumerate(stream):
        sp.push(f)
        for j in range(m):
            assert sp.cost(0, j) == pytest.approx(D[t, j], rel=1e-12, abs=1e-12)
            assert sp.started(0, j) == S[t, j]
            assert sp.reached(0, j) == A[t, j]


@pytest.mark.parametrize(("n", "m"), [(25, 8), (12, 12), (6, 15), (1, 4)])
def test_spring_is_the_best_dtw_over_all_starts(rng, n, m):
    """D(t, m-1) = min over starts s <= t of the offline DTW cost of stream[s..t] against
    the template, and the start it reports attains it."""
    stream = smooth_motion(rng, n, 3)
    template = smooth_motion(rng, m, 3)
    for t, (_, starts, _, _, _, _, _) in enumerate(pushed(Spring([template]), stream)):
        costs = [wooedtw.align(stream[s:t + 1], template, open_end=False).cost
                 for s in range(t + 1)]
        got = min(costs)
        assert costs[starts[0]] == pytest.approx(got, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(("n", "m", "fj"), [(30, 10, 4), (20, 12, 0), (9, 15, 14)])
def test_spring_reach_is_where_the_best_path_enters_first_j(rng, n, m, fj):
    """The reach frame of the complete match ending at t is the stream frame of the first
    cell on template frame `fj` of that match's optimal path (offline DTW of
    stream[start..t], backtraced)."""
    stream = smooth_motion(rng, n, 3)
    template = smooth_motion(rng, m, 3)
    for t, (_, starts, reached, _, _, _, _) in enumerate(
            pushed(Spring([template], first_frames=[fj]), stream)):
        path = wooedtw.align(stream[starts[0]:t + 1], template, open_end=False).path
        assert reached[0] == starts[0] + path[np.argmax(path[:, 1] == fj), 0]


def test_several_templates_ratios_limits_and_the_choice(rng):
    """Per template: best frame (at or after its first frame) and ratio by its yardstick,
    the complete match's ratio, and the lowest ratio at or below its threshold chosen."""
    stream = smooth_motion(rng, 40, 4)
    templates = [smooth_motion(rng, m, 4) for m in (7, 11, 5)]
    weights = [rng.uniform(0.1, 2.0, 4) for _ in templates]
    sticks = [np.cumsum(rng.uniform(0.5, 2.0, len(t))) for t in templates]
    first, limits = [2, 0, 4], [0.3, 0.25, 0.35]
    sp = Spring(templates, weights, yardsticks=sticks, first_frames=first, max_ratios=limits)
    naives = [naive.spring(naive.local_cost(stream, t, w), f)[0]
              for t, w, f in zip(templates, weights, first, strict=True)]
    for t, (end, _, _, chosen, best_j, best, lowest) in enumerate(pushed(sp, stream)):
        ratios = [D[t] / s for D, s in zip(naives, sticks, strict=True)]
        for v in range(3):
            r = ratios[v][first[v]:]
            assert best[v] == pytest.approx(r.min(), rel=1e-12)
            assert best_j[v] == first[v] + int(np.argmin(r))
            assert end[v] == pytest.approx(ratios[v][-1], rel=1e-12)
        ok = [v for v in range(3) if best[v] <= limits[v]]
        assert chosen == (min(ok, key=lambda v: best[v]) if ok else -1)
        assert lowest == min(best)


def test_single_precision_templates_cost_within_rounding(rng):
    """Templates stored in float32 (the monitor's detector): every cost within the
    rounding of the templates of float64's, the same state where no near-tie decides, and
    a dtype other than float32 or float64 refused."""
    stream = smooth_motion(rng, 30, 4)
    templates = [smooth_motion(rng, m, 4) for m in (9, 14)]
    weights = [rng.uniform(0.2, 2.0, 4) for _ in templates]
    exact = Spring(templates, weights, first_frames=[3, 0])
    single = Spring(templates, weights, first_frames=[3, 0], dtype=np.float32)
    for f in stream:
        exact.push(f)
        single.push(f)
        for v, m in enumerate(exact.lengths):
            for j in range(m):
                assert single.cost(v, j) == pytest.approx(exact.cost(v, j), rel=1e-5,
                                                          abs=1e-6)
        np.testing.assert_allclose(single.best_ratio, exact.best_ratio, rtol=1e-5)
    with pytest.raises(ValueError, match="dtype"):
        Spring(templates, dtype=np.float16)


@pytest.mark.parametrize("cap", [0.3, 0.9, 2.0])
def test_pruning_keeps_every_ratio_at_or_below_its_bound(rng, cap):
    """With `prune`, every best and complete-match ratio the bound covers, its frame, start
    and arrival, and the chosen template (thresholds below the bound) are those of the
    full recursion, while matches come and go, frames miss joints and paths are
    forgotten or dropped; the ratios above it are reported at least as high. Templates
    planted in a noisy stream, so that both sides of the bound occur."""
    k = 4
    templates = [smooth_motion(rng, m, k) for m in (12, 20, 7)]
    parts = [smooth_motion(rng, 15, k)]
    for i in range(9):
        parts += [templates[i % 3], smooth_motion(rng, int(rng.integers(3, 15)), k)]
    stream = np.concatenate(parts)
    stream = stream + rng.normal(0, 0.03, stream.shape)
    weights = [rng.uniform(0.2, 2.0, k) for _ in templates]
    sticks = [np.cumsum(rng.uniform(0.01, 0.05, len(t))) for t in templates]
    kw = dict(yardsticks=sticks, first_frames=[4, 0, 6], max_ratios=[cap * 0.9] * 3)
    full = Spring(templates, weights, **kw)
    pruned = Spring(templates, weights, prune=cap, **kw)
    below = above = 0
    for t, f in enumerate(stream):
        seen = rng.random(k) > 0.1
        for sp in (full, pruned):
            sp.seen[:] = seen
            if t == 60:
                sp.forget(55)
            if t == 100:
                sp.drop_before(95)
            if t == 40:
                sp.onset_after = 35
        chosen = full.push_checked(f), pruned.push_checked(f)
        assert chosen[0] == chosen[1]
        for v, m in enumerate(full.lengths):
            if full.best_ratio[v] <= cap:
                below += 1
                assert pruned.best_ratio[v] == full.best_ratio[v]
                j = int(full.best_frame[v])
                assert pruned.best_frame[v] == j
                assert pruned.started(v, j) == full.started(v, j)
                assert pruned.reached(v, j) == full.reached(v, j)
            else:
                above += 1
                assert pruned.best_ratio[v] >= full.best_ratio[v]
            if full.end_ratio[v] <= cap:
                assert pruned.end_ratio[v] == full.end_ratio[v]
                assert pruned.started(v, m - 1) == full.started(v, m - 1)
            else:
                assert pruned.end_ratio[v] > cap
    assert below > 50 and above > 50
    with pytest.raises(ValueError, match="prune"):
        Spring(templates, prune=0.0)


def test_forget_drops_every_path_that_started_before(rng):
    """After `forget(after)` the state is that of a stream starting at after + 1."""
    stream = smooth_motion(rng, 30, 3)
    template = smooth_motion(rng, 8, 3)
    sp = Spring([template])
    for f in stream[:12]:
        sp.push(f)
    sp.forget(11)
    fresh = Spring([template])
    for t in range(12, 30):
        sp.push(stream[t])
        fresh.push(stream[t], at=t)
        assert sp.started(0, 7) == fresh.started(0, 7) >= 12
        assert sp.end_ratio[0] == fresh.end_ratio[0]


def test_unmeasured_joints_leave_the_cost_at_full_weight(rng):
    """With joints not measured, the cost is that of the measured joints alone (template
    and stream without them), scaled by the full weight over theirs."""
    stream = smooth_motion(rng, 20, 5)
    template = smooth_motion(rng, 9, 5)
    w = np.array([0.5, 2.0, 1.0, 0.7, 1.3])
    seen = np.array([True, False, True, True, False])
    sp = Spring([template], [w])
    alone = Spring([template[:, seen]], [w[seen]])
    for f in stream:
        sp.seen[:] = seen
        sp.push(f)
        alone.push(np.ascontiguousarray(f[seen]))
        assert sp.cost(0, 8) == pytest.approx(alone.cost(0, 8) * w.sum() / w[seen].sum(),
                                              rel=1e-12)


def test_subsequence_finds_the_planted_copy(rng):
    template = smooth_motion(rng, 12, 3)
    stream = np.concatenate([smooth_motion(rng, 20, 3), template, smooth_motion(rng, 15, 3)])
    m = subsequence(stream, template)
    assert (m.start, m.end) == (20, 31) and m.cost == pytest.approx(0.0, abs=1e-12)
    # against brute force over every stretch
    best = min((wooedtw.align(stream[s:e + 1], template, open_end=False).cost, e)
               for e in range(len(stream)) for s in range(e + 1))
    assert m.cost == pytest.approx(best[0], abs=1e-12) and m.ratio == m.cost / 12


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), flips=st.lists(st.booleans(), min_size=12,
                                                      max_size=12))
def test_quaternion_signs_change_nothing(seed, flips):
    rng = np.random.default_rng(seed)
    stream = random_rotations(rng, 12, 2)
    template = random_rotations(rng, 5, 2)
    flipped = stream * np.where(flips, -1.0, 1.0)[:, None, None]
    a, b = subsequence(stream, template), subsequence(flipped, template)
    assert (a.start, a.end) == (b.start, b.end) and a.cost == pytest.approx(b.cost, abs=1e-12)


def test_bad_input_is_refused_with_the_argument_named(rng):
    t = random_rotations(rng, 5, 2)
    with pytest.raises(ValueError, match="templates: need at least one"):
        Spring([])
    with pytest.raises(ValueError, match=r"templates\[1\]: 3 joints"):
        Spring([t, random_rotations(rng, 5, 3)])
    with pytest.raises(ValueError, match=r"yardsticks\[0\]"):
        Spring([t], yardsticks=[np.zeros(5)])
    with pytest.raises(ValueError, match="first_frames"):
        Spring([t], first_frames=[5])
    with pytest.raises(ValueError, match="frame: expected shape"):
        Spring([t]).push(np.ones((3, 4)))
    with pytest.raises(ValueError, match="frame: contains NaN"):
        Spring([t]).push_checked(np.full((2, 4), np.nan))


def brute_best_matches(stream, template, n, lengths, exclude, overlap):
    """`best_matches` by brute force: per end frame the cheapest offline DTW over every
    start (the earliest start among equals, as SPRING keeps), ranked by cost, taken
    greedily."""
    m = len(template)
    ends = []
    for e in range(len(stream)):
        costs = [wooedtw.align(stream[s:e + 1], template, open_end=False).cost
                 for s in range(e + 1)]
        s = int(np.argmin(costs))
        ends.append((costs[s] / m, e, s))
    taken, out = list(exclude), []
    for _, e, s in sorted(ends, key=lambda x: (x[0], x[1])):
        if len(out) == n:
            break
        if not lengths[0] <= e - s + 1 <= lengths[1]:
            continue
        if any(min(e, d) - max(s, c) + 1 > overlap * min(e - s + 1, d - c + 1)
               for c, d in taken):
            continue
        taken.append((s, e))
        out.append((s, e))
    return out


def test_best_matches_equals_brute_force(rng):
    template = smooth_motion(rng, 6, 2)
    stream = np.concatenate([smooth_motion(rng, 8, 2), template, smooth_motion(rng, 5, 2),
                             template[::-1], template[::2], smooth_motion(rng, 6, 2)])
    for exclude, overlap in (((), 0.0), (((8, 13),), 0.1), (((0, 3), (20, 25)), 0.5)):
        got = best_matches(stream, template, 4, lengths=(3, 12), exclude=exclude,
                           overlap=overlap)
        want = brute_best_matches(stream, template, 4, (3, 12), exclude, overlap)
        assert [(g.start, g.end) for g in got] == want
        assert [g.ratio for g in got] == sorted(g.ratio for g in got)


def test_best_matches_finds_every_planted_copy(rng):
    """Three copies of a movement, one at half speed and one at double, among other
    movement: all three found, the exact copy first at no cost."""
    template = smooth_motion(rng, 16, 3)
    slow = np.repeat(template, 2, axis=0)
    fast = template[::2]
    parts = [smooth_motion(rng, 30, 3), template, smooth_motion(rng, 25, 3), slow,
             smooth_motion(rng, 25, 3), fast, smooth_motion(rng, 20, 3)]
    starts = np.cumsum([0] + [len(p) for p in parts])
    stream = np.concatenate(parts)
    got = best_matches(stream, template, 3, lengths=(6, 40))
    assert (got[0].start, got[0].end) == (starts[1], starts[2] - 1)
    assert got[0].cost == pytest.approx(0.0, abs=1e-12)
    spans = sorted((g.start, g.end) for g in got)
    for (a, b), k in zip(spans, (1, 3, 5), strict=True):
        assert abs(a - starts[k]) <= 2 and abs(b - (starts[k + 1] - 1)) <= 2


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 6), lo=st.integers(1, 8),
       extra=st.integers(0, 10), overlap=st.sampled_from([0.0, 0.1, 0.5]))
def test_best_matches_respect_their_bounds(seed, n, lo, extra, overlap):
    rng = np.random.default_rng(seed)
    stream = random_rotations(rng, 40, 2)
    template = random_rotations(rng, 6, 2)
    exclude = [(10, 15)]
    got = best_matches(stream, template, n, lengths=(lo, lo + extra), exclude=exclude,
                       overlap=overlap)
    assert len(got) <= n
    spans = [(g.start, g.end) for g in got]
    for k, (a, b) in enumerate(spans):
        assert lo <= b - a + 1 <= lo + extra
        for c, d in spans[:k] + exclude:
            assert min(b, d) - max(a, c) + 1 <= overlap * min(b - a + 1, d - c + 1)
    assert [g.ratio for g in got] == sorted(g.ratio for g in got)


def test_best_matches_refuses_bad_arguments(rng):
    t = random_rotations(rng, 5, 2)
    s = random_rotations(rng, 20, 2)
    with pytest.raises(ValueError, match="n: a count"):
        best_matches(s, t, -1)
    with pytest.raises(ValueError, match="overlap: a share"):
        best_matches(s, t, 2, overlap=1.0)
    with pytest.raises(ValueError, match="lengths: need"):
        best_matches(s, t, 2, lengths=(5, 2))
    with pytest.raises(ValueError, match="stream has 2 joints"):
        best_matches(s, random_rotations(rng, 5, 3), 2)
