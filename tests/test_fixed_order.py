"""pycma's algebra in fixed order: the same answers as numpy's, and no BLAS or LAPACK."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wooedtw.fitting import fixed_order
from wooedtw.fitting.weights import CMAConfig, optimise_weights

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_subnormal=False)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(1, 7), st.integers(1, 7), st.data())
def test_dot_is_numpy_dot_in_every_shape(n, k, m, data):
    a = data.draw(arrays(np.float64, (n, k), elements=finite))
    b = data.draw(arrays(np.float64, (k, m), elements=finite))
    v = data.draw(arrays(np.float64, (k,), elements=finite))
    w = data.draw(arrays(np.float64, (n,), elements=finite))
    for x, y in [(a, b), (a, v), (w, a), (v, v), (a, 2.0)]:
        got, want = fixed_order.dot(x, y), np.dot(x, y)
        assert np.shape(got) == np.shape(want)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def test_dot_sums_in_index_order():
    # 1e16 + 1 - 1e16 is 0 in index order, 1 in other orders
    a = np.array([1e16, 1.0, -1e16])
    assert fixed_order.dot(a, np.ones(3)) == ((1e16 + 1.0) - 1e16)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 12), st.data())
def test_eigh_decomposes_like_lapack(n, data):
    x = data.draw(arrays(np.float64, (n, n), elements=st.floats(-10, 10, allow_nan=False)))
    c = x @ x.T + np.eye(n) * data.draw(st.floats(0, 5))
    w, v = fixed_order.eigh(c)
    np.testing.assert_allclose(w, np.linalg.eigvalsh(c), rtol=1e-9, atol=1e-9 * (1 + abs(c).max()))
    assert np.all(np.diff(w) >= 0)
    np.testing.assert_allclose(v.T @ v, np.eye(n), atol=1e-10)
    np.testing.assert_allclose(v @ np.diag(w) @ v.T, c, atol=1e-9 * (1 + abs(c).max()))


def test_eigh_of_nearly_equal_eigenvalues_is_a_function_of_the_matrix():
    rng = np.random.default_rng(3)
    y = rng.normal(size=(6, 19))
    c = 0.9 * np.eye(19) + 0.1 * y.T @ y / 6  # 13 equal eigenvalues: CMA-ES after one step
    w1, v1 = fixed_order.eigh(c)
    w2, v2 = fixed_order.eigh(c.copy())
    assert w1.tobytes() == w2.tobytes() and v1.tobytes() == v2.tobytes()


def test_eigh_refuses_what_is_no_square_finite_matrix():
    with pytest.raises(ValueError, match="square"):
        fixed_order.eigh(np.ones((2, 3)))
    with pytest.raises(ValueError, match="NaN"):
        fixed_order.eigh(np.array([[1.0, np.nan], [np.nan, 1.0]]))


def test_norm_and_cond():
    x = np.array([3.0, 4.0])
    assert fixed_order.norm(x) == 5.0
    assert fixed_order.cond(np.diag([1.0, 4.0])) == pytest.approx(4.0)


def _pairs():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(40, 3, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    segs = np.repeat(np.arange(4), 10)
    return [(q[::-1].copy(), q, segs[::-1].copy(), segs), (q, q, segs, segs)]


def test_cma_search_calls_no_blas_or_lapack(monkeypatch):
    """Every BLAS and LAPACK entry point of numpy raises while pycma searches: the
    search must not reach one (the fixed-order algebra stands in for each)."""
    cfg = CMAConfig(iterations=6, fractions=(0.5, 1.0))
    pairs = _pairs()
    want = optimise_weights(pairs, cfg, progress=lambda m: None)

    def refuse(*args, **kwargs):
        raise AssertionError("BLAS or LAPACK called during the CMA-ES search")

    for name in ("dot", "inner", "vdot", "matmul", "tensordot"):  # einsum: no BLAS
        monkeypatch.setattr(np, name, refuse)
    for name in ("eigh", "eigvalsh", "eig", "norm", "cond", "svd", "cholesky", "solve", "inv"):
        monkeypatch.setattr(np.linalg, name, refuse)
    # the evaluator itself is numba; only pycma runs through the patched names
    got = optimise_weights(pairs, cfg, progress=lambda m: None)
    assert got.weights.tobytes() == want.weights.tobytes()
    assert [h["sigma"] for h in got.history] == [h["sigma"] for h in want.history]


def test_pycma_is_left_as_it_was():
    import cma

    optimise_weights(_pairs(), CMAConfig(iterations=2, fractions=(1.0,)), progress=lambda m: None)
    assert cma.evolution_strategy.np is np and cma.sampler.np is np
