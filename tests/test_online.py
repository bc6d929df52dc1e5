import numpy as np
import pytest
from conftest import random_rotations, smooth_motion
from hypothesis import given, settings
from hypothesis import strategies as st

import wooedtw


@pytest.mark.parametrize("path_weighting", [False, True])
@pytest.mark.parametrize("diagonal_weight", [1.0, 2.0])
@pytest.mark.parametrize("backtrace", ["ratio", "steps"])
def test_online_equals_batch_for_every_prefix(rng, path_weighting, diagonal_weight, backtrace):
    q, r = smooth_motion(rng, 70, 5, 1.2), smooth_motion(rng, 50, 5)
    w = rng.uniform(0.1, 2, 5)
    kw = dict(path_weighting=path_weighting, diagonal_weight=diagonal_weight,
              backtrace=backtrace)
    al = wooedtw.OnlineAligner(r, w, **kw)
    for i in range(len(q)):
        j = al.push(q[i])
        a = wooedtw.align(q[: i + 1], r, w, open_end=True, **kw)
        assert j == a.end
        np.testing.assert_array_equal(al.path(), a.path)
        b = al.alignment()
        assert b.cost == a.cost  # bit for bit, not approximately
        assert b.length == a.length
    assert al.n_frames == len(q)  # grew past its first capacity? no: but see next test


def test_online_grows_and_resets(rng):
    q, r = random_rotations(rng, 300, 2), random_rotations(rng, 20, 2)
    al = wooedtw.OnlineAligner(r, path_weighting=True)
    est = [al.push(f) for f in q]  # past the initial capacity of 256
    a = wooedtw.align(q, r, path_weighting=True)
    np.testing.assert_array_equal(al.path(), a.path)
    np.testing.assert_array_equal(al.estimates, est)
    al.reset()
    assert al.n_frames == 0
    assert al.push(q[0]) == wooedtw.align(q[:1], r, path_weighting=True).end
    # a second repetition after reset: the two-row D / L buffers hold the last run's rows
    for f in q[100:140]:
        al.push(f)
    b = wooedtw.align(np.concatenate([q[:1], q[100:140]]), r, path_weighting=True)
    c = al.alignment()
    np.testing.assert_array_equal(c.path, b.path)
    assert (c.end, c.cost, c.length) == (b.end, b.cost, b.length)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 25), m=st.integers(1, 25), k=st.integers(1, 4),
    seed=st.integers(0, 2**31 - 1), plw=st.booleans(),
)
def test_online_equals_batch_property(n, m, k, seed, plw):
    rng = np.random.default_rng(seed)
    q, r = random_rotations(rng, n, k), random_rotations(rng, m, k)
    al = wooedtw.OnlineAligner(r, path_weighting=plw)
    ests = [al.push(f) for f in q]
    for i in range(n):
        assert ests[i] == wooedtw.align(q[: i + 1], r, path_weighting=plw).end
    np.testing.assert_array_equal(al.path(), wooedtw.align(q, r, path_weighting=plw).path)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 20), m=st.integers(1, 20), seed=st.integers(0, 2**31 - 1),
       plw=st.booleans(), oe=st.booleans())
def test_sign_flips_and_scaling_change_nothing(n, m, seed, plw, oe):
    rng = np.random.default_rng(seed)
    q, r = smooth_motion(rng, n, 3), smooth_motion(rng, m, 3, 0.8)
    a = wooedtw.align(q, r, open_end=oe, path_weighting=plw)
    flip = rng.choice([-1.0, 1.0], size=q.shape[:2])[..., None]
    b = wooedtw.align(q * flip, r, open_end=oe, path_weighting=plw)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.cost == pytest.approx(b.cost, rel=1e-9, abs=1e-12)
    steps = np.diff(a.path, axis=0)
    assert (steps >= 0).all() and (steps.sum(axis=1) >= 1).all() and (steps <= 1).all()


def test_push_rejects_bad_frames(rng):
    r = random_rotations(rng, 10, 3)
    al = wooedtw.OnlineAligner(r, path_weighting=True)
    with pytest.raises(ValueError, match=r"frame: expected shape \(3, 4\)"):
        al.push(np.ones((2, 4)))
    with pytest.raises(ValueError, match="frame: contains NaN or inf"):
        al.push(np.full((3, 4), np.nan))
    with pytest.raises(ValueError, match="frame: has a zero-length quaternion"):
        al.push(np.zeros((3, 4)))
    assert al.n_frames == 0  # a rejected frame leaves no trace
    with pytest.raises(ValueError, match="no frames pushed yet"):
        al.path()
    with pytest.raises(ValueError, match="reference_segments: not given"):
        al.push(r[0])
        al.segment()


def test_online_segmentation_transfers_reference_labels(rng):
    r = smooth_motion(rng, 40, 4)
    labels = np.repeat(np.arange(4), 10)
    al = wooedtw.OnlineAligner(r, reference_segments=labels)
    seen = []
    for f in r[:35]:
        al.push(f)
        seen.append(al.segment())
    np.testing.assert_array_equal(seen, labels[:35])
    assert al.progress == pytest.approx(34 / 39)


def test_float32_online_is_close_to_exact(rng):
    q, r = smooth_motion(rng, 120, 19, 1.1), smooth_motion(rng, 100, 19)
    exact = wooedtw.OnlineAligner(r)
    fast = wooedtw.OnlineAligner(r, dtype=np.float32)
    e64 = np.array([exact.push(f) for f in q])
    e32 = np.array([fast.push(f) for f in q])
    assert np.mean(e64 == e32) > 0.95
    assert np.abs(e64 - e32).max() <= 3
    a, b = exact.alignment(), fast.alignment()
    assert b.cost == pytest.approx(a.cost, rel=1e-4)
    with pytest.raises(ValueError, match="dtype: must be float32 or float64"):
        wooedtw.OnlineAligner(r, dtype=np.int32)


def test_a_new_aligner_starts_with_the_compiled_entry_points(rng):
    """A new instance per repetition costs what a reset one does: it finds the kernels'
    entry points resolved by an earlier instance of the same precision."""
    ref, q = smooth_motion(rng, 40, 3), smooth_motion(rng, 30, 3)
    first = wooedtw.OnlineAligner(ref, path_weighting=True)
    for f in q:
        first.push(f)
    first.path()
    second = wooedtw.OnlineAligner(ref, path_weighting=True)
    assert second._kernel is first._kernel and second._trace is first._trace
    for f in q:
        second.push(f)
    np.testing.assert_array_equal(second.path(),
                                  wooedtw.align(q, ref, path_weighting=True).path)


@pytest.mark.parametrize("plw", [False, True])
def test_a_copied_aligner_goes_on_as_the_original(rng, plw):
    """copy.deepcopy of an aligner mid-input (a spawned monitor's followers): the copy's
    further estimates, cost and path are the original's."""
    import copy

    ref = smooth_motion(rng, 30, 3)
    query = smooth_motion(rng, 40, 3)
    al = wooedtw.OnlineAligner(ref, path_weighting=plw)
    for f in query[:15]:
        al.push(f)
    copies = [copy.deepcopy(al), copy.deepcopy(al)]
    for f in query[15:]:
        want = al.push(f)
        assert [c.push(f) for c in copies] == [want, want]
    for c in copies:
        a, b = c.alignment(), al.alignment()
        assert (a.cost, a.length, a.end) == (b.cost, b.length, b.end)
        np.testing.assert_array_equal(a.path, b.path)
        assert c.end_cost == al.end_cost
