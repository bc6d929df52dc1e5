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


@intrinsic
def ratio_row(typingctx, s, pd, pl, cd, cl, diag_w, tiny):
    """Row i >= 1 of WOOE-DTW's recursion with the paper's backtrace codes for all lanes,
    frames 1 .. m-1 (frame 0 is the caller's): the same IEEE operations in the same order
    as the numba loop it replaces in `batch._dp_lanes`, so the results are identical, but
    with the left neighbour's D and L carried in registers and nothing spilled.

    ``s`` is the (6, m, LANES) state array: planes ``pd``, ``pl`` (previous row's D, L),
    ``cd``, ``cl`` (this row's), 4 minus the local cost, 5 the codes (as floats).
    """
    if not (isinstance(s, types.Array) and s.ndim == 3 and s.layout == "C"
            and isinstance(s.dtype, types.Float) and diag_w == s.dtype
            and tiny == s.dtype and all(isinstance(t, types.Integer)
                                        for t in (pd, pl, cd, cl))):
        return None
    dtype = s.dtype
    sig = types.void(s, pd, pl, cd, cl, diag_w, tiny)

    def codegen(context, builder, signature, args):
        fty = context.get_value_type(dtype)
        width = _VECTOR_BYTES * 8 // dtype.bitwidth
        n_vec = LANES // width
        vty = ir.VectorType(fty, width)
        i32, i64 = ir.IntType(32), ir.IntType(64)
        arr = context.make_array(signature.args[0])(context, builder, args[0])
        m = builder.extract_value(arr.shape, 1)
        planes = [context.cast(builder, v, t, types.int64)
                  for v, t in zip(args[1:5], signature.args[1:5], strict=True)]
        p_d, p_l, c_d_plane, c_l_plane = planes
        undef = ir.Constant(vty, ir.Undefined)
        splat = ir.Constant(ir.VectorType(i32, width), [0] * width)

        def broadcast(x):
            return builder.shuffle_vector(
                builder.insert_element(undef, x, ir.Constant(i32, 0)), undef, splat)

        def vconst(x):
            return ir.Constant(vty, [ir.Constant(fty, x)] * width)

        zero, one, two = vconst(0.0), vconst(1.0), vconst(2.0)
        dw, tn = broadcast(args[5]), broadcast(args[6])

        def ptr(plane, j, v):
            off = builder.add(builder.mul(builder.add(builder.mul(plane, m), j),
                                          ir.Constant(i64, LANES)), ir.Constant(i64, v * width))
            return builder.bitcast(builder.gep(arr.data, [off]), vty.as_pointer())

        def load(plane, j, v):
            return builder.load(ptr(plane, j, v), align=4)

        cost_plane, code_plane = ir.Constant(i64, 4), ir.Constant(i64, 5)
        j0 = ir.Constant(i64, 0)
        # the left neighbour's D and L, carried from frame to frame (promoted to registers)
        left = [(cgutils.alloca_once_value(builder, load(c_d_plane, j0, v)),
                 cgutils.alloca_once_value(builder, load(c_l_plane, j0, v)))
                for v in range(n_vec)]
        b = builder
        with cgutils.for_range(builder, b.sub(m, ir.Constant(i64, 1))) as loop:
            j = b.add(loop.index, ir.Constant(i64, 1))
            jm = loop.index
            for v in range(n_vec):
                neg = b.fneg(load(cost_plane, j, v))
                mc = b.select(b.fcmp_ordered(">", zero, neg), zero, neg)  # max(-cost, 0)
                dd, ld = load(p_d, jm, v), load(p_l, jm, v)
                du, lu = load(p_d, j, v), load(p_l, j, v)
                dl, ll = b.load(left[v][0]), b.load(left[v][1])
                cdg = b.fadd(dd, b.fmul(dw, mc))
                ldg = b.fadd(ld, one)
                cup = b.fadd(du, mc)
                lup = b.fadd(lu, one)
                take_d = b.fcmp_ordered("<=", b.fmul(cdg, lup), b.fmul(cup, ldg))
                bc = b.select(take_d, cdg, cup)
                bl = b.select(take_d, ldg, lup)
                clf = b.fadd(dl, mc)
                llf = b.fadd(ll, one)
                x = b.fsub(b.fmul(clf, bl), b.fmul(bc, llf))
                take_l = b.fcmp_ordered("<", x, b.select(take_d, zero, tn))
                d_new = b.select(take_l, clf, bc)
                l_new = b.select(take_l, llf, bl)
                b.store(d_new, ptr(c_d_plane, j, v), align=4)
                b.store(l_new, ptr(c_l_plane, j, v), align=4)
                # the paper's backtrace: smallest D / L among the predecessors
                t_l = b.fcmp_ordered("<", b.fmul(dl, ld), b.fmul(dd, ll))
                rd = b.select(t_l, dl, dd)
                rl = b.select(t_l, ll, ld)
                t_u = b.fcmp_ordered("<", b.fmul(du, rl), b.fmul(rd, lu))
                code = b.select(t_u, two, b.select(t_l, one, zero))
                b.store(code, ptr(code_plane, j, v), align=4)
                b.store(d_new, left[v][0])
                b.store(l_new, left[v][1])
        return context.get_dummy_value()

    return sig, codegen
