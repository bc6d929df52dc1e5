"""Linear algebra that rounds the same on every CPU, for pycma's CMA-ES.

pycma computes its search state with ``numpy.dot`` and ``numpy.linalg.eigh``, which run in
BLAS and LAPACK: OpenBLAS picks its kernels by the CPU (FMA or not, AVX2 or AVX-512), so
the same seed rounds differently on another machine. After the first generation the
covariance matrix has many nearly equal eigenvalues, whose eigenvectors any rounding
turns freely, so a last-digit difference becomes a different search. Here every product
is summed in index order in a numba loop (no fast-math, so LLVM neither reorders nor
fuses it whatever the target CPU) and the eigendecomposition is cyclic Jacobi, which
needs only products, sums, division and square roots, all rounded exactly by IEEE 754.

`fixed_order_cma` swaps these into pycma's modules for the duration of a search; the
rest of pycma's numpy calls are element-wise or reductions, which the workflow makes
CPU-independent by running numpy on its baseline kernels (docs/results.md).
"""

from __future__ import annotations

import contextlib
import sys
import threading
import types

import numba
import numpy as np


@numba.njit(cache=True)
def _matmul(a, b):
    n, k = a.shape
    m = b.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(m):
            s = 0.0
            for t in range(k):
                s += a[i, t] * b[t, j]
            out[i, j] = s
    return out


@numba.njit(cache=True)
def _jacobi(c, max_sweeps):
    n = c.shape[0]
    a = c.copy()
    v = np.eye(n)
    for _ in range(max_sweeps):
        off = 0.0
        for p in range(n):
            for q in range(p + 1, n):
                off += a[p, q] * a[p, q]
        if off == 0.0:
            break
        for p in range(n):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                cs = 1.0 / np.sqrt(t * t + 1.0)
                sn = t * cs
                for r in range(n):  # columns p and q
                    arp = a[r, p]
                    arq = a[r, q]
                    a[r, p] = cs * arp - sn * arq
                    a[r, q] = sn * arp + cs * arq
                for r in range(n):  # rows p and q
                    apr = a[p, r]
                    aqr = a[q, r]
                    a[p, r] = cs * apr - sn * aqr
                    a[q, r] = sn * apr + cs * aqr
                a[p, q] = 0.0
                a[q, p] = 0.0
                for r in range(n):
                    vrp = v[r, p]
                    vrq = v[r, q]
                    v[r, p] = cs * vrp - sn * vrq
                    v[r, q] = sn * vrp + cs * vrq
    w = np.empty(n)
    for i in range(n):
        w[i] = a[i, i]
    order = np.argsort(w, kind="mergesort")  # stable: ties keep index order
    return w[order], v[:, order]


def dot(a, b, out=None):
    """``numpy.dot`` of float arrays of up to two dimensions, summed in index order."""
    a = np.asarray(a)
    b = np.asarray(b)
    if out is not None or a.ndim > 2 or b.ndim > 2 or not (
            np.issubdtype(a.dtype, np.floating) or np.issubdtype(b.dtype, np.floating)):
        return np.dot(a, b, out=out) if out is not None else np.dot(a, b)
    if a.ndim == 0 or b.ndim == 0:
        return a * b
    a2 = np.ascontiguousarray(a.reshape(1, -1) if a.ndim == 1 else a, dtype=np.float64)
    b2 = np.ascontiguousarray(b.reshape(-1, 1) if b.ndim == 1 else b, dtype=np.float64)
    if a2.shape[1] != b2.shape[0]:
        raise ValueError(f"shapes {a.shape} and {b.shape} not aligned")
    r = _matmul(a2, b2)
    if a.ndim == 1 and b.ndim == 1:
        return np.float64(r[0, 0])
    if a.ndim == 1:
        return r[0]
    if b.ndim == 1:
        return r[:, 0]
    return r


def eigh(c, UPLO="L"):  # noqa: N803 (numpy's signature)
    """Eigenvalues (ascending) and eigenvectors (columns) of a symmetric matrix, by
    cyclic Jacobi: the result depends on the matrix only, never on the CPU."""
    c = np.asarray(c, dtype=np.float64)
    if c.ndim != 2 or c.shape[0] != c.shape[1]:
        raise ValueError(f"eigh: a square matrix is needed, got shape {c.shape}")
    if not np.isfinite(c).all():
        raise ValueError("eigh: the matrix has NaN or infinite entries")
    low = np.tril(c) if UPLO == "L" else np.triu(c)
    sym = low + low.T - np.diag(np.diag(c))
    return _jacobi(np.ascontiguousarray(sym), 100)


def eigvalsh(c, UPLO="L"):  # noqa: N803
    """The eigenvalues of `eigh`."""
    return eigh(c, UPLO)[0]


def norm(x, ord=None, axis=None, keepdims=False):  # noqa: A002 (numpy's signature)
    """The Euclidean (Frobenius) norm summed in index order; other norms by numpy."""
    x = np.asarray(x)
    if ord is not None or axis is not None or keepdims or not np.issubdtype(
            x.dtype, np.floating):
        return np.linalg.norm(x, ord=ord, axis=axis, keepdims=keepdims)
    f = np.ascontiguousarray(x, dtype=np.float64).reshape(1, -1)
    return np.float64(np.sqrt(_matmul(f, f.T)[0, 0]))


def cond(c, p=None):
    """The 2-norm condition number of a symmetric matrix (pycma's correlation matrix)."""
    c = np.asarray(c, dtype=np.float64)
    if p is not None or c.ndim != 2 or not np.array_equal(c, c.T):
        return np.linalg.cond(c, p)
    w = np.abs(eigvalsh(c))
    return np.inf if w.min() == 0 else w.max() / w.min()


class _Forward(types.ModuleType):
    """A module of its own attributes and, for every other name, `target`'s."""

    def __init__(self, name: str, target: types.ModuleType, **own):
        super().__init__(name)
        self._target = target
        self.__dict__.update(own)

    def __getattr__(self, name):
        return getattr(self._target, name)


_LINALG = _Forward("numpy.linalg (fixed order)", np.linalg, eigh=eigh, eigvalsh=eigvalsh,
                   norm=norm, cond=cond)
_NUMPY = _Forward("numpy (fixed order)", np, dot=dot, linalg=_LINALG)
_LOCK = threading.RLock()


@contextlib.contextmanager
def fixed_order_cma():
    """pycma's modules see `dot`, `eigh`, `norm` and `cond` of this module instead of
    BLAS and LAPACK while the block runs (one search at a time per process)."""
    import cma

    with _LOCK:
        swapped = []
        for name, mod in list(sys.modules.items()):
            if (name == "cma" or name.startswith("cma.")) and getattr(mod, "np", None) is np:
                mod.np = _NUMPY
                swapped.append(mod)
        try:
            yield cma
        finally:
            for mod in swapped:
                mod.np = np
