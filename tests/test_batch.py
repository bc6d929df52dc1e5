from fractions import Fraction

import numpy as np
import pytest
from conftest import smooth_motion
from numba import njit

import wooedtw
from wooedtw.dtw._lanes import LANES, weighted_costs


@njit
def _weighted_costs(a, w, out):
    weighted_costs(a, w, out)


def _pairs(rng, count=4, k=5):
    pairs = []
    ref = smooth_motion(rng, 45, k)
    rseg = np.repeat(np.arange(5), 9)
    for _ in range(count):
        n = int(rng.integers(20, 60))
        q = smooth_motion(rng, n, k, rng.uniform(0.7, 1.3))
        qseg = np.minimum(np.arange(n) * 5 // n, 4)
        pairs.append((q, ref, qseg, rseg))
    return pairs


FRACTIONS = [0.05, 0.2, 0.5, 0.8, 1.0]
MODES = [
    dict(path_weighting=True),
    dict(path_weighting=True, backtrace="steps"),
    dict(path_weighting=True, diagonal_weight=2.0),
    dict(path_weighting=True, backtrace="steps", diagonal_weight=2.0),
    dict(path_weighting=False),
    dict(path_weighting=False, diagonal_weight=2.0),
    dict(path_weighting=False, open_end=False),
]


def _expected(pairs, w, mode):
    out = np.empty((len(pairs), len(FRACTIONS)))
    ends = np.empty((len(pairs), len(FRACTIONS)), dtype=int)
    for p, (q, r, qs, rs) in enumerate(pairs):
        for f, frac in enumerate(FRACTIONS):
            n = wooedtw.prefix_length(len(q), frac)
            a = wooedtw.align(q[:n], r, w, **mode)
            out[p, f] = wooedtw.alignment_quality(a.path, qs, rs)
            ends[p, f] = a.end
    return out, ends


@pytest.mark.parametrize("mode", MODES, ids=str)
def test_batch_float64_equals_align(rng, mode):
    pairs = _pairs(rng)
    weights = rng.uniform(0.2, 2.0, size=(7, 5))
    ev = wooedtw.BatchEvaluator(pairs, FRACTIONS, dtype=np.float64, **mode)
    got, ends = ev.evaluate(weights)
    assert got.shape == ends.shape == (7, len(pairs), len(FRACTIONS))
    for b, w in enumerate(weights):
        quality, end = _expected(pairs, w, mode)
        np.testing.assert_allclose(got[b], quality, atol=1e-12)
        np.testing.assert_array_equal(ends[b], end)
    np.testing.assert_allclose(ev.error(weights), (1 - got).sum(axis=(1, 2)))


@pytest.mark.parametrize("mode", MODES[:3], ids=str)
@pytest.mark.parametrize("shape", [(1, 30), (30, 1), (1, 1), (90, 4), (4, 90)])
def test_batch_equals_align_on_extreme_shapes(rng, mode, shape):
    n, m = shape
    q, r = smooth_motion(rng, n, 5), smooth_motion(rng, m, 5)
    qs, rs = np.arange(n) * 3 // n, np.arange(m) * 3 // m
    weights = rng.uniform(0.2, 2.0, size=(3, 5))
    got, ends = wooedtw.BatchEvaluator([(q, r, qs, rs)], FRACTIONS, dtype=np.float64,
                                       **mode).evaluate(weights)
    for b, w in enumerate(weights):
        quality, end = _expected([(q, r, qs, rs)], w, mode)
        np.testing.assert_allclose(got[b], quality, atol=1e-12)
        np.testing.assert_array_equal(ends[b], end)


def test_batch_float32_refuses_pairs_too_long_to_count(rng):
    q, r = smooth_motion(rng, 3000, 2), smooth_motion(rng, 1096, 2)
    pair = (q, r, np.zeros(3000, int), np.zeros(1096, int))
    with pytest.raises(ValueError, match=r"pairs\[0\]: 3000 query plus 1096 reference frames "
                       "exceed the 4095 the float32 evaluator counts exactly"):
        wooedtw.BatchEvaluator([pair], FRACTIONS)
    wooedtw.BatchEvaluator([(q[:-1], r, pair[2][:-1], pair[3])], FRACTIONS)  # 4095 is fine
    wooedtw.BatchEvaluator([pair], FRACTIONS, dtype=np.float64)


def test_batch_float32_is_close_to_float64(rng):
    pairs = _pairs(rng, count=6)
    weights = rng.uniform(0.5, 1.5, size=(12, 5))
    e64 = wooedtw.BatchEvaluator(pairs, FRACTIONS, dtype=np.float64).quality(weights)
    e32 = wooedtw.BatchEvaluator(pairs, FRACTIONS).quality(weights)
    # rounding may flip a near-tie somewhere, never much of an alignment
    assert np.abs(e32 - e64).max() < 0.05
    assert np.abs(e32 - e64).mean() < 0.002


def test_batch_rejects_bad_input(rng):
    pairs = _pairs(rng, count=1)
    with pytest.raises(ValueError, match="pairs: is empty"):
        wooedtw.BatchEvaluator([], FRACTIONS)
    with pytest.raises(ValueError, match=r"pairs\[0\] query_segments: expected"):
        q, r, qs, rs = pairs[0]
        wooedtw.BatchEvaluator([(q, r, qs[:-1], rs)], FRACTIONS)
    ev = wooedtw.BatchEvaluator(pairs, FRACTIONS)
    with pytest.raises(ValueError, match=r"weights: expected shape \(batch, 5\)"):
        ev.quality(np.ones((2, 4)))
    with pytest.raises(ValueError, match="weights: must be finite and non-negative"):
        ev.quality(-np.ones((2, 5)))


def test_sym2_end_matches_dtw_python(rng):
    """symmetric2 (diagonal weight 2) with the open end chosen by D / (n + j), as
    dtw-python's open_end does for normalisable patterns."""
    import dtw

    pairs = _pairs(rng, count=3)
    ev = wooedtw.BatchEvaluator(pairs, FRACTIONS, path_weighting=False, diagonal_weight=2.0,
                                end="n+m", dtype=np.float64)
    got, ends = ev.evaluate(np.ones((1, 5)))
    for p, (q, r, qs, rs) in enumerate(pairs):
        for f, frac in enumerate(FRACTIONS):
            n = wooedtw.prefix_length(len(q), frac)
            res = dtw.dtw(wooedtw.local_cost(q[:n], r), step_pattern=dtw.symmetric2,
                          open_end=True)
            path = np.column_stack([res.index1, res.index2])
            assert ends[0, p, f] == res.jmin
            assert got[0, p, f] == pytest.approx(wooedtw.alignment_quality(path, qs, rs))
    with pytest.raises(ValueError, match="end: 'ratio'"):
        wooedtw.BatchEvaluator(pairs, FRACTIONS, path_weighting=False, end="ratio")


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("m", [1, 3, 4, 5, 37])  # whole blocks of frames and the rest
def test_weighted_costs_equal_plain_sum_clamped(rng, dtype, m):
    k = 19
    a = rng.uniform(0, 1, (k, m)).astype(dtype)
    w = rng.uniform(-2, 2, (k + 1, LANES)).astype(dtype)  # the last row is added last
    out = np.full((m, LANES), np.nan, dtype=dtype)
    _weighted_costs(a, w, out)
    # the same sum in the same order with one rounding per term, in exact arithmetic
    # (Fraction; float() of a Fraction rounds correctly), frame by frame
    for j in range(m):
        for t in range(LANES):
            acc = 0.0
            for d in range(k):
                acc = float(Fraction(float(a[d, j])) * Fraction(float(w[d, t])) + Fraction(acc))
                acc = float(dtype(acc))
            acc = float(dtype(float(Fraction(acc) + Fraction(float(w[k, t])))))
            acc = max(acc, 0.0)  # costs clamped at zero
            if dtype == np.float64:
                assert out[j, t] == acc
            else:  # float32 rounding through float64: a double rounding may differ by 1 ulp
                assert abs(out[j, t] - acc) <= 4 * np.spacing(np.float32(abs(acc)))
    exact = np.maximum(a.astype(np.float64).T @ w[:k].astype(np.float64) + w[k], 0)
    assert (exact == 0).any() and (exact > 0).any()  # both sides of the clamp tested
    np.testing.assert_allclose(out, exact, rtol=0, atol=k * np.finfo(dtype).eps * 8)
