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


class _Vectors:
    """The AVX2-sized vector type of one float dtype and the IR pieces both kernels use."""

    def __init__(self, context, builder, dtype):
        self.builder = builder
        self.fty = context.get_value_type(dtype)
        self.width = _VECTOR_BYTES * 8 // dtype.bitwidth
        self.n_vec = LANES // self.width  # vectors per frame: 2 for float32, 4 for float64
        self.vty = ir.VectorType(self.fty, self.width)
        self._undef = ir.Constant(self.vty, ir.Undefined)
        self._splat = ir.Constant(ir.VectorType(ir.IntType(32), self.width), [0] * self.width)

    def const(self, x):
        return ir.Constant(self.vty, [ir.Constant(self.fty, x)] * self.width)

    def broadcast(self, x):
        b = self.builder
        return b.shuffle_vector(b.insert_element(self._undef, x, ir.Constant(ir.IntType(32), 0)),
                                self._undef, self._splat)

    def at(self, ptr, offset):
        """Pointer to the vector at element ``offset`` of ``ptr``."""
        return self.builder.bitcast(self.builder.gep(ptr, [offset]), self.vty.as_pointer())


def _i64(v):
    return ir.Constant(ir.IntType(64), v)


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
        vec = _Vectors(context, builder, dtype)
        width, n_vec = vec.width, vec.n_vec
        per_block = _ACCUMULATORS // n_vec  # frames per block
        a_arr, w_arr, o_arr = (context.make_array(t)(context, builder, v)
                               for t, v in zip(signature.args, args, strict=True))
        k = builder.extract_value(a_arr.shape, 0)
        m = builder.extract_value(a_arr.shape, 1)
        fma = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(vec.vty, [vec.vty] * 3),
            f"llvm.fma.v{width}f{dtype.bitwidth}")
        zero = vec.const(0.0)

        def block(j0, frames):
            # allocas: LLVM promotes them to registers (mem2reg), as the asm shows
            accs = [cgutils.alloca_once_value(builder, zero) for _ in range(frames * n_vec)]
            with cgutils.for_range(builder, k) as loop:
                d = loop.index
                row = builder.mul(d, _i64(LANES))
                wv = [builder.load(vec.at(w_arr.data, builder.add(row, _i64(v * width))),
                                   align=4) for v in range(n_vec)]
                base = builder.add(builder.mul(d, m), j0)
                for u in range(frames):
                    x = builder.load(builder.gep(a_arr.data, [builder.add(base, _i64(u))]))
                    xv = vec.broadcast(x)
                    for v in range(n_vec):
                        acc = accs[u * n_vec + v]
                        builder.store(builder.call(fma, [xv, wv[v], builder.load(acc)]), acc)
            for u in range(frames):
                row = builder.mul(builder.add(j0, _i64(u)), _i64(LANES))
                for v in range(n_vec):
                    builder.store(builder.load(accs[u * n_vec + v]),
                                  vec.at(o_arr.data, builder.add(row, _i64(v * width))),
                                  align=4)

        blocks = builder.sdiv(m, _i64(per_block))
        with cgutils.for_range(builder, blocks) as loop:
            block(builder.mul(loop.index, _i64(per_block)), per_block)
        done = builder.mul(blocks, _i64(per_block))
        with cgutils.for_range(builder, builder.sub(m, done)) as loop:
            block(builder.add(done, loop.index), 1)
        return context.get_dummy_value()

    return sig, codegen


def _plw_row(ratio_codes: bool):
    """The row kernel of the path-length weighted recursion, storing the paper's backtrace
    codes (``ratio_codes``) or the forward choices."""

    @intrinsic
    def row(typingctx, s, pd, pl, cd, cl, diag_w, tiny):
        if not (isinstance(s, types.Array) and s.ndim == 3 and s.layout == "C"
                and isinstance(s.dtype, types.Float) and diag_w == s.dtype
                and tiny == s.dtype and all(isinstance(t, types.Integer)
                                            for t in (pd, pl, cd, cl))):
            return None
        dtype = s.dtype
        sig = types.void(s, pd, pl, cd, cl, diag_w, tiny)

        def codegen(context, builder, signature, args):
            b = builder
            vec = _Vectors(context, builder, dtype)
            arr = context.make_array(signature.args[0])(context, builder, args[0])
            m = b.extract_value(arr.shape, 1)
            p_d, p_l, c_d, c_l = (context.cast(b, v, t, types.int64)
                                  for v, t in zip(args[1:5], signature.args[1:5], strict=True))
            zero, one, two = vec.const(0.0), vec.const(1.0), vec.const(2.0)
            dw, tn = vec.broadcast(args[5]), vec.broadcast(args[6])

            def ptr(plane, j, v):
                off = b.add(b.mul(b.add(b.mul(plane, m), j), _i64(LANES)), _i64(v * vec.width))
                return vec.at(arr.data, off)

            def load(plane, j, v):
                return b.load(ptr(plane, j, v), align=4)

            cost_plane, code_plane = _i64(4), _i64(5)
            # the left neighbour's D and L, carried from frame to frame (in registers)
            left = [(cgutils.alloca_once_value(b, load(c_d, _i64(0), v)),
                     cgutils.alloca_once_value(b, load(c_l, _i64(0), v)))
                    for v in range(vec.n_vec)]
            with cgutils.for_range(b, b.sub(m, _i64(1))) as loop:
                jm = loop.index
                j = b.add(jm, _i64(1))
                for v in range(vec.n_vec):
                    neg = b.fneg(load(cost_plane, j, v))
                    mc = b.select(b.fcmp_ordered(">", zero, neg), zero, neg)  # max(-cost, 0)
                    dd, ld = load(p_d, jm, v), load(p_l, jm, v)
                    du, lu = load(p_d, j, v), load(p_l, j, v)
                    dl, ll = b.load(left[v][0]), b.load(left[v][1])
                    # forward: smallest (D + M) / (L + 1), ties diag, left, up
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
                    b.store(d_new, ptr(c_d, j, v), align=4)
                    b.store(l_new, ptr(c_l, j, v), align=4)
                    if ratio_codes:  # the paper's backtrace: smallest D / L predecessor
                        t_l = b.fcmp_ordered("<", b.fmul(dl, ld), b.fmul(dd, ll))
                        rd = b.select(t_l, dl, dd)
                        rl = b.select(t_l, ll, ld)
                        t_u = b.fcmp_ordered("<", b.fmul(du, rl), b.fmul(rd, lu))
                        code = b.select(t_u, two, b.select(t_l, one, zero))
                    else:
                        code = b.select(take_l, one, b.select(take_d, zero, two))
                    b.store(code, ptr(code_plane, j, v), align=4)
                    b.store(d_new, left[v][0])
                    b.store(l_new, left[v][1])
            return context.get_dummy_value()

        return sig, codegen

    return row


#: Row i >= 1 of the path-length weighted recursion for all lanes, frames 1 .. m-1 (frame 0
#: is the caller's), with the left neighbour's D and L carried in registers. ``s`` is the
#: (6, m, LANES) state array: planes ``pd``, ``pl`` (previous row's D, L), ``cd``, ``cl``
#: (this row's), 4 minus the local cost, 5 the codes (as floats). The comparisons are those
#: of `_kernels.dp_row` (cross-multiplied, the same tie rules), so the float64 evaluator
#: agrees with `align` (tested). ``ratio_row`` stores the paper's backtrace codes,
#: ``forward_row`` the forward choices.
ratio_row = _plw_row(True)
forward_row = _plw_row(False)
