"""Fused multiply-add for numba kernels.

LLVM only fuses ``a * b + c`` under fast-math contraction, and then per call site, which
would let the same row function round differently where it is inlined into `align` and
into `OnlineAligner.push`. An explicit intrinsic rounds once, the same way everywhere.
"""

from numba import types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` with a single rounding (all three float64, or all float32)."""
    if not (a == b == c and isinstance(a, types.Float)):
        return None
    sig = a(a, b, c)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return sig, codegen
