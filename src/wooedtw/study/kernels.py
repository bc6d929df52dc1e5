"""The numpy kernels a study runs on, so that its tables are the same on every x86-64 CPU.

numpy picks SIMD kernels by the CPU (``X86_V3``: AVX2 and FMA, ``X86_V4``: AVX-512, ...):
its sums, ``sin``, ``exp`` and ``arctan2`` of float64 round differently on each, and the
synthetic squats, the variance weights and pycma's search state with them. Disabling
every dispatched kernel leaves numpy's baseline (``X86_V2`` in numpy 2.4), which every
CPU that runs this numpy has, so the same code rounds the same everywhere. The workflow
sets this for its jobs; BLAS and LAPACK are kept out of the tables instead (pycma's
algebra runs in `fitting.fixed_order`), and numba kernels need nothing (no fast-math: LLVM keeps
the order of every sum and fuses nothing the code does not ask for).
"""

from __future__ import annotations

import os

ENV = "NPY_DISABLE_CPU_FEATURES"


def dispatched() -> list[str]:
    """The CPU features numpy dispatches beyond its baseline (empty where it has none)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__
    except ImportError:  # numpy < 2 kept these in numpy.core
        from numpy.core._multiarray_umath import __cpu_dispatch__
    return list(__cpu_dispatch__)


def pinned_environment(environ: dict | None = None) -> dict[str, str]:
    """The environment variables that pin numpy to its baseline kernels in new processes.

    Features already disabled in `environ` (default ``os.environ``) stay disabled.
    """
    have = _disabled(os.environ if environ is None else environ)
    features = have + [f for f in dispatched() if f not in have]
    return {ENV: " ".join(features)} if features else {}


def numpy_pinned() -> bool:
    """Whether this process's numpy runs on its baseline kernels only."""
    return set(dispatched()) <= set(_disabled(os.environ))


def _disabled(environ) -> list[str]:
    # numpy reads the variable's features separated by spaces or commas
    return environ.get(ENV, "").replace(",", " ").split()
