"""Weighted sums for the 16 weight-vector lanes of the batch evaluator, as LLVM vector code.

Each query row needs ``out[j, t] = sum_d a[d, j] w[d, t]`` for every reference frame j and
lane t: a (m x K) by (K x 16) matrix product with K about 20. BLAS is slow on so thin a
product (OpenBLAS sgemm reaches about 12 GFLOP/s here, with packing overheads per call),
and numba's loops keep the 16 accumulators of a frame in memory. This intrinsic emits the
register-blocked kernel directly: for a block of frames it holds the accumulators of all
lanes in vector registers and streams the joints through them, one fused multiply-add per
term. The sum runs over d in order with one rounding per term, so its result does not
depend on the CPU or on a BLAS build (OpenBLAS picks its kernels, and with them the
rounding, per CPU): the fitness of a weight vector is the same on every machine.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

LANES = 16  # weight vectors per kernel call
_VECTOR_BYTES = 32  # one AVX2 register; wider machines run the same code, narrower split it
_ACCUMULATORS = 8  # vector accumulators per block of frames: half the 16 AVX2 registers


def _is_c_matrix(t) -> bool:
    return isinstance(t, types.Array) and t.ndim == 2 and t.layout == "C"


@intrinsic
def weighted_lanes(typingctx, a, w, out):
    """``out[j, t] = sum_d a[d, j] * w[d, t]`` for a (K, m), w (K, LANES), out (m, LANES).

    All three C-contiguous of one float type; the caller guarantees the shapes (checked
    by `BatchEvaluator`, which owns the buffers).
    """
    if not (_is_c_matrix(a) and _is_c_matrix(w) and _is_c_matrix(out)
            and isinstance(a.dtype, types.Float) and a.dtype == w.dtype == out.dtype):
        return None
    dtype = a.dtype
    sig = types.void(a, w, out)

    def codegen(context, builder, signature, args):
        fty = context.get_value_type(dtype)
        width = _VECTOR_BYTES * 8 // dtype.bitwidth
        n_vec = LANES // width  # vectors per frame: 2 for float32, 4 for float64
        per_block = _ACCUMULATORS // n_vec  # frames per block
        vty = ir.VectorType(fty, width)
        i32, i64 = ir.IntType(32), ir.IntType(64)

        def const(v):
            return ir.Constant(i64, v)

        a_arr, w_arr, o_arr = (context.make_array(t)(context, builder, v)
                               for t, v in zip(signature.args, args, strict=True))
        k = builder.extract_value(a_arr.shape, 0)
        m = builder.extract_value(a_arr.shape, 1)
        fma = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(vty, [vty] * 3),
            f"llvm.fma.v{width}f{dtype.bitwidth}")
        zero = ir.Constant(vty, [ir.Constant(fty, 0.0)] * width)
        undef = ir.Constant(vty, ir.Undefined)
        splat = ir.Constant(ir.VectorType(i32, width), [0] * width)

        def vector_at(ptr, offset):
            return builder.bitcast(builder.gep(ptr, [offset]), vty.as_pointer())

        def block(j0, frames):
            # allocas: LLVM promotes them to registers (mem2reg), as the asm shows
            accs = [cgutils.alloca_once_value(builder, zero) for _ in range(frames * n_vec)]
            with cgutils.for_range(builder, k) as loop:
                d = loop.index
                row = builder.mul(d, const(LANES))
                wv = [builder.load(vector_at(w_arr.data, builder.add(row, const(v * width))),
                                   align=4) for v in range(n_vec)]
                base = builder.add(builder.mul(d, m), j0)
                for u in range(frames):
                    x = builder.load(builder.gep(a_arr.data, [builder.add(base, const(u))]))
                    xv = builder.shuffle_vector(builder.insert_element(undef, x, ir.Constant(
                        i32, 0)), undef, splat)
                    for v in range(n_vec):
                        acc = accs[u * n_vec + v]
                        builder.store(builder.call(fma, [xv, wv[v], builder.load(acc)]), acc)
            for u in range(frames):
                row = builder.mul(builder.add(j0, const(u)), const(LANES))
                for v in range(n_vec):
                    builder.store(builder.load(accs[u * n_vec + v]),
                                  vector_at(o_arr.data, builder.add(row, const(v * width))),
                                  align=4)

        blocks = builder.sdiv(m, const(per_block))
        with cgutils.for_range(builder, blocks) as loop:
            block(builder.mul(loop.index, const(per_block)), per_block)
        done = builder.mul(blocks, const(per_block))
        with cgutils.for_range(builder, builder.sub(m, done)) as loop:
            block(builder.add(done, loop.index), 1)
        return context.get_dummy_value()

    return sig, codegen
