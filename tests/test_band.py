"""The online band (`wooedtw.Band`): its window, and every kernel against a plain banded
recursion."""

import numpy as np
import pytest
from conftest import smooth_motion
from naive import align_in_band, band_window, local_cost

import wooedtw


@pytest.mark.parametrize("typical,speed,width", [(40, 1.5, 0.05), (25, 1.2, 0.0),
                                                  (80, 2.0, 0.1), (40, 1.0, 0.0)])
def test_band_window_is_the_stated_formula_and_connected(typical, speed, width):
    band = wooedtw.Band(typical, speed, width)
    m = 45
    prev = None
    for i in range(150):
        lo, hi = band.limits(i, m)
        assert (lo, hi) == band_window(i, m, typical, speed, width)
        assert 0 <= lo <= hi <= m - 1
        if prev is not None:  # monotone and reachable from the row before by one step
            assert prev[0] <= lo <= prev[1] + 1 and hi >= prev[1]
        prev = (lo, hi)
    assert band.limits(0, m)[0] == 0 and band.limits(10_000, m) == (m - 1, m - 1)


@pytest.mark.parametrize("plw", [True, False])
@pytest.mark.parametrize("speed", [1.1, 1.5])
def test_align_in_band_equals_the_plain_banded_recursion(rng, plw, speed):
    ref = smooth_motion(rng, 40, 4)
    band = wooedtw.Band(30, speed, 0.05)
    for _ in range(3):
        q = smooth_motion(rng, int(rng.integers(10, 60)), 4, rng.uniform(0.5, 2.0))
        w = rng.uniform(0.2, 2.0, 4)
        cost = local_cost(q, ref, w)
        for n in (1, 5, len(q) // 2, len(q)):
            path, end, d = align_in_band(cost[:n], lambda i: band.limits(i, len(ref)), plw)
            a = wooedtw.align(q[:n], ref, w, path_weighting=plw, band=band)
            assert a.end == end
            np.testing.assert_allclose(a.cost, d, rtol=1e-12)
            np.testing.assert_array_equal(a.path, path)
            for i, j in a.path:  # the path never leaves the window
                lo, hi = band.limits(int(i), len(ref))
                assert lo <= j <= hi


def test_band_changes_the_alignment_of_a_fast_input_and_a_wide_one_does_not(rng):
    ref = smooth_motion(rng, 60, 4)
    q = ref[::3]  # three times the tempo: the band (speed 1.5) must hold it back
    narrow = wooedtw.align(q, ref, band=wooedtw.Band(60, 1.5, 0.05))
    free = wooedtw.align(q, ref)
    assert narrow.end <= wooedtw.Band(60, 1.5, 0.05).limits(len(q) - 1, 60)[1] < free.end
    wide = wooedtw.align(q, ref, band=wooedtw.Band(60, 100.0, 1.0))
    assert free.end == wide.end and np.array_equal(free.path, wide.path)


@pytest.mark.parametrize("plw", [True, False])
def test_online_and_batch_in_band_equal_align(rng, plw):
    ref = smooth_motion(rng, 45, 5)
    rseg = np.repeat(np.arange(5), 9)
    band = wooedtw.Band(40, 1.3, 0.05)
    pairs = []
    for _ in range(3):
        n = int(rng.integers(20, 70))
        q = smooth_motion(rng, n, 5, rng.uniform(0.5, 1.8))
        pairs.append((q, ref, np.minimum(np.arange(n) * 5 // n, 4), rseg))
    w = rng.uniform(0.2, 2.0, 5)
    fractions = [0.1, 0.5, 1.0]
    ev = wooedtw.BatchEvaluator(pairs, fractions, path_weighting=plw, band=band,
                                dtype=np.float64)
    quality, ends, costs = ev.evaluate(w, costs=True)
    for p, (q, r, qs, rs) in enumerate(pairs):
        al = wooedtw.OnlineAligner(r, w, path_weighting=plw, band=band)
        est = [al.push(f) for f in q]
        for f, frac in enumerate(fractions):
            n = wooedtw.prefix_length(len(q), frac)
            a = wooedtw.align(q[:n], r, w, path_weighting=plw, band=band)
            assert est[n - 1] == a.end == ends[0, p, f]
            assert quality[0, p, f] == pytest.approx(
                wooedtw.alignment_quality(a.path, qs, rs), abs=1e-12)
            np.testing.assert_allclose(costs[0, p, f], a.cost, rtol=1e-12)
        assert al.end_cost == pytest.approx(wooedtw.align(q, r, w, path_weighting=plw,
                                                          band=band).cost, rel=1e-12)


def test_band_refuses_offline_alignment_and_bad_settings(rng):
    ref = smooth_motion(rng, 20, 2)
    with pytest.raises(ValueError, match="band: is for open-end"):
        wooedtw.align(ref, ref, open_end=False, band=wooedtw.Band(20))
    for kw, msg in [({"speed": 0.5}, "speed"), ({"width": -1}, "width"),
                    ({"typical_frames": 0}, "typical_frames")]:
        with pytest.raises(ValueError, match=msg):
            wooedtw.Band(**{"typical_frames": 20, **kw})
