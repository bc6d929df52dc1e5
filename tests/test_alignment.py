import dtw
import naive
import numpy as np
import pytest
from conftest import random_rotations, smooth_motion

import wooedtw

SHAPES = [(1, 1), (1, 9), (9, 1), (2, 2), (13, 11), (40, 6), (6, 40), (25, 30)]
MODES = [
    dict(open_end=False),
    dict(open_end=True),
    dict(open_end=True, diagonal_weight=2.0),
    dict(open_end=False, diagonal_weight=2.0),
    dict(open_end=True, path_weighting=True),
    dict(open_end=False, path_weighting=True),
    dict(open_end=True, path_weighting=True, backtrace="steps"),
    dict(open_end=True, path_weighting=True, diagonal_weight=2.0),
]


def check_path(path, n, end):
    assert tuple(path[0]) == (0, 0)
    assert tuple(path[-1]) == (n - 1, end)
    steps = np.diff(path, axis=0)
    assert ((steps == [1, 1]) | (steps == [1, 0]) | (steps == [0, 1])).all(axis=1).all()


def test_local_cost_matches_naive_and_is_sign_invariant(rng):
    q, r = random_rotations(rng, 7, 5), random_rotations(rng, 9, 5)
    w = rng.uniform(0, 3, size=5)
    expected = naive.local_cost(q, r, w)
    np.testing.assert_allclose(wooedtw.local_cost(q, r, w), expected, atol=1e-12)
    flips = rng.choice([-1.0, 1.0], size=q.shape[:2])[..., None]
    np.testing.assert_allclose(wooedtw.local_cost(q * flips, r, w), expected, atol=1e-12)
    np.testing.assert_allclose(wooedtw.local_cost(3.0 * q, r, w), expected, atol=1e-12)
    assert np.allclose(np.diag(wooedtw.local_cost(q, q)), 0, atol=1e-12)
    assert (wooedtw.local_cost(q, r) >= 0).all()


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("mode", MODES, ids=lambda m: ",".join(f"{k}={v}" for k, v in m.items()))
def test_align_matches_naive(rng, shape, mode):
    n, m = shape
    for q, r in [
        (random_rotations(rng, n, 4), random_rotations(rng, m, 4)),
        (smooth_motion(rng, n, 4, 1.0), smooth_motion(rng, m, 4, 1.3)),
    ]:
        cost = wooedtw.local_cost(q, r)
        rule = mode.get("backtrace", "ratio")
        nmode = {k: v for k, v in mode.items() if k != "backtrace"}
        path, end, total = naive.align(cost, rule=rule, **nmode)
        a = wooedtw.align(q, r, **mode)
        assert a.end == end
        np.testing.assert_array_equal(a.path, path)
        assert a.cost == pytest.approx(total, rel=1e-12)
        check_path(a.path, n, a.end)


def _dtw_python(cost, pattern, open_end):
    res = dtw.dtw(cost, step_pattern=pattern, open_end=open_end)
    path = np.column_stack([res.index1, res.index2])
    return path, int(res.jmin), float(res.distance)


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("open_end", [False, True])
@pytest.mark.parametrize("diagonal_weight", [1.0, 2.0])
def test_align_matches_dtw_python(rng, shape, open_end, diagonal_weight):
    base = dtw.symmetric1 if diagonal_weight == 1.0 else dtw.symmetric2
    # open_end on a normalisable pattern divides by N+M; hint="N" keeps the plain argmin
    pattern = dtw.StepPattern(base.mx, hint="N")
    n, m = shape
    for q, r in [
        (random_rotations(rng, n, 3), random_rotations(rng, m, 3)),
        (smooth_motion(rng, n, 3), smooth_motion(rng, m, 3, 0.7)),
    ]:
        cost = wooedtw.local_cost(q, r)
        path, end, total = _dtw_python(cost, pattern, open_end)
        a = wooedtw.align(q, r, open_end=open_end, diagonal_weight=diagonal_weight)
        np.testing.assert_array_equal(a.path, path)
        assert a.end == end
        assert a.cost == pytest.approx(total, rel=1e-12)


def test_ties_follow_dtw_python_order(rng):
    # constant frames: every cost is 0, every predecessor ties
    q = np.zeros((6, 2, 4))
    q[..., 0] = 1
    r = np.zeros((9, 2, 4))
    r[..., 0] = 1
    for open_end in (False, True):
        path, end, _ = _dtw_python(wooedtw.local_cost(q, r), dtw.StepPattern(
            dtw.symmetric1.mx, hint="N"), open_end)
        a = wooedtw.align(q, r, open_end=open_end)
        np.testing.assert_array_equal(a.path, path)
        assert a.end == end
    # repeated frames with a few distinct ones
    frames = random_rotations(rng, 3, 2)
    q, r = frames[rng.integers(0, 3, 12)], frames[rng.integers(0, 3, 10)]
    for mode in MODES:
        rule = mode.get("backtrace", "ratio")
        nmode = {k: v for k, v in mode.items() if k != "backtrace"}
        path, end, _ = naive.align(wooedtw.local_cost(q, r), rule=rule, **nmode)
        a = wooedtw.align(q, r, **mode)
        np.testing.assert_array_equal(a.path, path)


def test_open_end_on_a_prefix_of_the_reference(rng):
    r = smooth_motion(rng, 80, 5)
    for cut in (10, 40, 79):
        for plw in (False, True):
            a = wooedtw.align(r[:cut], r, path_weighting=plw)
            assert a.end == cut - 1
            np.testing.assert_array_equal(a.path, np.column_stack([np.arange(cut)] * 2))
            assert a.cost == pytest.approx(0, abs=1e-9)


def test_path_weighting_end_minimises_ratio_and_steps_retrace_length():
    rng = np.random.default_rng(1)
    q, r = smooth_motion(rng, 30, 3), smooth_motion(rng, 50, 3, 1.5)
    a = wooedtw.align(q, r, path_weighting=True, backtrace="steps")
    D, L, _ = naive.accumulate(wooedtw.local_cost(q, r), path_weighting=True)
    assert a.end == int(np.argmin(D[-1] / L[-1]))
    assert a.length == L[-1, a.end]
    assert a.length == len(a.path)  # the steps backtrace retraces the counted path
    assert a.normalized_cost == pytest.approx(D[-1, a.end] / L[-1, a.end])


def test_weights_scale_and_select_joints(rng):
    q, r = random_rotations(rng, 10, 3), random_rotations(rng, 12, 3)
    a1 = wooedtw.align(q, r, [1.0, 2.0, 0.5])
    a2 = wooedtw.align(q, r, [2.0, 4.0, 1.0])
    np.testing.assert_array_equal(a1.path, a2.path)
    assert a2.cost == pytest.approx(2 * a1.cost)
    # zero weight: that joint does not matter
    r2 = r.copy()
    r2[:, 2] = random_rotations(rng, 12, 1)[:, 0]
    np.testing.assert_array_equal(
        wooedtw.align(q, r, [1, 1, 0]).path, wooedtw.align(q, r2, [1, 1, 0]).path
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(query=np.full((3, 2, 4), np.nan)), "query: contains NaN or inf"),
        (dict(query=np.zeros((3, 2, 4))), "query: zero-length quaternion"),
        (dict(query=np.ones((3, 2, 3))), "query: last axis must hold 4"),
        (dict(query=np.ones((3, 4))), "query: expected an array of shape"),
        (dict(query=np.ones((0, 2, 4))), "query: is empty"),
        (dict(reference=np.ones((5, 3, 4))), "query has 2 joints but reference has 3"),
        (dict(weights=[1.0]), "weights: expected 2 joint weights"),
        (dict(weights=[1.0, -1.0]), "weights: must be non-negative"),
        (dict(weights=[1.0, np.inf]), "weights: contains NaN or inf"),
        (dict(diagonal_weight=0), "diagonal_weight: must be a positive"),
        (dict(backtrace="fancy"), "backtrace: must be one of"),
        (dict(reference=np.full((5, 2, 4), np.inf)), "reference: contains NaN or inf"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = dict(query=np.ones((3, 2, 4)), reference=np.ones((5, 2, 4)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        wooedtw.align(**args)
