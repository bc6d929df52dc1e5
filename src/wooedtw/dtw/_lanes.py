"""The batch evaluator's row kernels for its 12 weight-vector lanes, as LLVM vector code.

Each query row needs ``out[j, t] = sum_d a[d, j] w[d, t]`` for every reference frame j and
lane t: a (m x K) by (K x 12) matrix product with K about 20. BLAS is slow on so thin a
product (OpenBLAS sgemm reaches about 12 GFLOP/s here, with packing overheads per call),
and numba's loops keep the accumulators of a frame in memory. `weighted_costs` emits the
register-blocked kernel directly: for a block of frames it holds the accumulators of all
lanes in vector registers and streams the joints through them, one fused multiply-add per
term. The sum runs over d in order with one rounding per term, so its result does not
depend on the CPU or on a BLAS build (OpenBLAS picks its kernels, and with them the
rounding, per CPU): the fitness of a weight vector is the same on every machine.

`ratio_row` and its siblings are WOOE-DTW's recursion over one row for all lanes, with
the left neighbour carried in registers.

12 lanes, the paper's 12 offspring per CMA-ES generation, are one 8-wide and one 4-wide
float32 vector (three 4-wide for float64): no lane is idle, where 16 lanes left a quarter
of the arithmetic unused.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

LANES = 12  # weight vectors per kernel call: one CMA-ES generation of the paper
_VECTOR_BYTES = 32  # one AVX2 register; wider machines run the same code, narrower split it
_ACCUMULATORS = 8  # vector accumulators per block of frames: half the 16 AVX2 registers


def _is_c_matrix(t) -> bool:
    return isinstance(t, types.Array) and t.ndim == 2 and t.layout == "C"


class _Vectors:
    """The vector pieces covering the LANES lanes of one float dtype, and the IR helpers
    both kernels use.

    Lanes are split into AVX2-sized vectors and one narrower vector for the rest (12
    float32 lanes: 8 + 4; 12 float64 lanes: 4 + 4 + 4), so no arithmetic is spent on lanes
    that do not exist: a non-power-of-two LLVM vector would be widened to 16 lanes.
    """

    def __init__(self, context, builder, dtype):
        self.builder = builder
        self.fty = context.get_value_type(dtype)
        full = _VECTOR_BYTES * 8 // dtype.bitwidth
        self.pieces = []  # (first lane, vector type)
        lane = 0
        while lane < LANES:
            width = full
            while width > LANES - lane:
                width //= 2
            self.pieces.append((lane, ir.VectorType(self.fty, width)))
            lane += width

    def const(self, vty, x):
        return ir.Constant(vty, [ir.Constant(self.fty, x)] * vty.count)

    def broadcast(self, vty, x):
        b = self.builder
        undef = ir.Constant(vty, ir.Undefined)
        splat = ir.Constant(ir.VectorType(ir.IntType(32), vty.count), [0] * vty.count)
        return b.shuffle_vector(b.insert_element(undef, x, ir.Constant(ir.IntType(32), 0)),
                                undef, splat)

    def at(self, vty, ptr, offset):
        """Pointer to the vector of type ``vty`` at element ``offset`` of ``ptr``."""
        return self.builder.bitcast(self.builder.gep(ptr, [offset]), vty.as_pointer())


def _i64(v):
    return ir.Constant(ir.IntType(64), v)


@intrinsic
def weighted_costs(typingctx, a, w, out):
    """``out[j, t] = max(sum_d a[d, j] * w[d, t] + w[K, t], 0)`` for a (K, m),
    w (K + 1, LANES), out (m, LANES): the local costs of one query row for all lanes, when
    ``a`` holds |q.r| per joint and ``w`` minus the weights, then their sum. The sum runs
    over d in order, one rounding per term, the last row of ``w`` added last (an addition
    rather than a multiply-add by one: the same result, off the two pipes that multiply
    on some CPUs). The clamp keeps a cost that rounding made slightly negative at zero, as
    `local_cost` does.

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
        pieces = vec.pieces
        per_block = max(1, _ACCUMULATORS // len(pieces))  # frames per block
        a_arr, w_arr, o_arr = (context.make_array(t)(context, builder, v)
                               for t, v in zip(signature.args, args, strict=True))
        k = builder.extract_value(a_arr.shape, 0)
        m = builder.extract_value(a_arr.shape, 1)
        fma = {vty.count: cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(vty, [vty] * 3),
            f"llvm.fma.v{vty.count}f{dtype.bitwidth}") for _, vty in pieces}

        def block(j0, frames):
            # allocas: LLVM promotes them to registers (mem2reg), as the asm shows
            accs = [[cgutils.alloca_once_value(builder, vec.const(vty, 0.0))
                     for _, vty in pieces] for _ in range(frames)]
            with cgutils.for_range(builder, k) as loop:
                d = loop.index
                row = builder.mul(d, _i64(LANES))
                wv = [builder.load(vec.at(vty, w_arr.data, builder.add(row, _i64(lane))),
                                   align=4) for lane, vty in pieces]
                base = builder.add(builder.mul(d, m), j0)
                for u in range(frames):
                    x = builder.load(builder.gep(a_arr.data, [builder.add(base, _i64(u))]))
                    for (_, vty), w_v, acc in zip(pieces, wv, accs[u], strict=True):
                        xv = vec.broadcast(vty, x)
                        builder.store(builder.call(fma[vty.count], [xv, w_v, builder.load(acc)]),
                                      acc)
            last = builder.mul(k, _i64(LANES))
            offset = [builder.load(vec.at(vty, w_arr.data, builder.add(last, _i64(lane))),
                                   align=4) for lane, vty in pieces]
            for u in range(frames):
                row = builder.mul(builder.add(j0, _i64(u)), _i64(LANES))
                for (lane, vty), acc, off in zip(pieces, accs[u], offset, strict=True):
                    x = builder.fadd(builder.load(acc), off)
                    zero = vec.const(vty, 0.0)
                    x = builder.select(builder.fcmp_ordered(">", zero, x), zero, x)
                    builder.store(x,
                                  vec.at(vty, o_arr.data, builder.add(row, _i64(lane))),
                                  align=4)

        blocks = builder.sdiv(m, _i64(per_block))
        with cgutils.for_range(builder, blocks) as loop:
            block(builder.mul(loop.index, _i64(per_block)), per_block)
        done = builder.mul(blocks, _i64(per_block))
        with cgutils.for_range(builder, builder.sub(m, done)) as loop:
            block(builder.add(done, loop.index), 1)
        return context.get_dummy_value()

    return sig, codegen


def _plw_cell(b, vec, vty, kind, mc, cdg, cup, dd, du, dl, vd, vu, vl, ld, lu, ll, tn):
    """One cell of the path-length weighted recursion for one vector of lanes: the V of
    the predecessor the backtrace steps to, and the cell's D and L."""
    zero, one = vec.const(vty, 0.0), vec.const(vty, 1.0)
    # forward: smallest (D + M) / (L + 1), ties diag, left, up
    ldg = b.fadd(ld, one)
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
    if kind == "ratio":  # the paper's backtrace: smallest D / L predecessor
        t_l = b.fcmp_ordered("<", b.fmul(dl, ld), b.fmul(dd, ll))
        rd = b.select(t_l, dl, dd)
        rl = b.select(t_l, ll, ld)
        t_u = b.fcmp_ordered("<", b.fmul(du, rl), b.fmul(rd, lu))
        v_prev = b.select(t_u, vu, b.select(t_l, vl, vd))
    else:
        v_prev = b.select(take_l, vl, b.select(take_d, vd, vu))
    return v_prev, d_new, l_new


def _row(kind: str, unit_diagonal: bool):
    """The row kernel of one recursion: ``"ratio"`` (path-length weighting, V follows the
    paper's backtrace), ``"forward"`` (path-length weighting, V follows the forward
    choices) or ``"plain"`` (OE-DTW's smallest D, with a diagonal weight; L not kept);
    ``unit_diagonal`` drops the multiplication by a diagonal weight of 1 (exact either
    way)."""

    @intrinsic
    def row(typingctx, s, pd, pl, pv, cd, cl, cv, inc, diag_w, tiny):
        planes = (pd, pl, pv, cd, cl, cv)
        if not (isinstance(s, types.Array) and s.ndim == 3 and s.layout == "C"
                and isinstance(s.dtype, types.Float) and diag_w == s.dtype
                and tiny == s.dtype and isinstance(inc, types.Array) and inc.ndim == 1
                and inc.dtype == s.dtype and all(isinstance(t, types.Integer) for t in planes)):
            return None
        dtype = s.dtype
        sig = types.void(s, *planes, inc, diag_w, tiny)

        def codegen(context, builder, signature, args):
            b = builder
            vec = _Vectors(context, builder, dtype)
            arr = context.make_array(signature.args[0])(context, builder, args[0])
            inc_arr = context.make_array(signature.args[7])(context, builder, args[7])
            m = b.extract_value(arr.shape, 1)
            p_d, p_l, p_v, c_d, c_l, c_v = (
                context.cast(b, v, t, types.int64)
                for v, t in zip(args[1:7], signature.args[1:7], strict=True))
            dw_x, tn_x = args[8], args[9]

            def ptr(vty, plane, j, lane):
                off = b.add(b.mul(b.add(b.mul(plane, m), j), _i64(LANES)), _i64(lane))
                return vec.at(vty, arr.data, off)

            def load(vty, plane, j, lane):
                return b.load(ptr(vty, plane, j, lane), align=4)

            cost_plane = _i64(COST)
            # the left neighbour's D, L and V, carried from frame to frame (in registers)
            carry = [tuple(cgutils.alloca_once_value(b, load(vty, plane, _i64(0), lane))
                           for plane in (c_d, c_l, c_v)) for lane, vty in vec.pieces]
            with cgutils.for_range(b, b.sub(m, _i64(1))) as loop:
                jm = loop.index
                j = b.add(jm, _i64(1))
                step = b.load(b.gep(inc_arr.data, [j]))
                for (lane, vty), (left_d, left_l, left_v) in zip(
                        vec.pieces, carry, strict=True):
                    mc = load(vty, cost_plane, j, lane)
                    dd, du = load(vty, p_d, jm, lane), load(vty, p_d, j, lane)
                    dl, vl = b.load(left_d), b.load(left_v)
                    cdg = b.fadd(dd, mc if unit_diagonal
                                 else b.fmul(vec.broadcast(vty, dw_x), mc))
                    cup = b.fadd(du, mc)
                    vd, vu = load(vty, p_v, jm, lane), load(vty, p_v, j, lane)
                    if kind == "plain":
                        # smallest D; ties diagonal, left, up (as `_kernels.dp_row`)
                        take_d = b.fcmp_ordered("<=", cdg, cup)
                        bc = b.select(take_d, cdg, cup)
                        clf = b.fadd(dl, mc)
                        take_l = b.or_(b.fcmp_ordered("<", clf, bc),
                                       b.and_(b.fcmp_ordered("==", clf, bc), b.not_(take_d)))
                        d_new = b.select(take_l, clf, bc)
                        b.store(d_new, ptr(vty, c_d, j, lane), align=4)
                        v_prev = b.select(take_l, vl, b.select(take_d, vd, vu))
                    else:
                        v_prev, d_new, l_new = _plw_cell(
                            b, vec, vty, kind, mc, cdg, cup, dd, du, dl, vd, vu, vl,
                            load(vty, p_l, jm, lane), load(vty, p_l, j, lane),
                            b.load(left_l), vec.broadcast(vty, tn_x))
                        b.store(d_new, ptr(vty, c_d, j, lane), align=4)
                        b.store(l_new, ptr(vty, c_l, j, lane), align=4)
                        b.store(l_new, left_l)
                    v_new = b.fadd(v_prev, vec.broadcast(vty, step))
                    b.store(v_new, ptr(vty, c_v, j, lane), align=4)
                    b.store(d_new, left_d)
                    b.store(v_new, left_v)
            return context.get_dummy_value()

        return sig, codegen

    return row


#: Row i >= 1 of a recursion for all lanes, frames 1 .. m-1 (frame 0 is the caller's).
#: ``s`` is the (7, m, LANES) state array: planes ``pd``, ``pl``, ``pv`` (previous row's
#: D, L and V), ``cd``, ``cl``, ``cv`` (this row's) and `COST`, the local costs of this
#: row. V counts the cells of the backtrace from a cell and those among them whose labels
#: agree, as ``count * base + agreeing``: each cell adds ``inc[j]`` (``base`` plus 1 where
#: the labels of the two frames agree) to the V of the predecessor the backtrace steps to,
#: so a prefix's alignment quality is read off its end cell with no backtrace and no
#: stored choices. The comparisons are those of `_kernels.dp_row` and `_kernels.backtrace`
#: (cross-multiplied, the same tie rules), so the float64 evaluator agrees with `align`
#: (tested). ``ratio_row*`` follow the paper's backtrace with path-length weighting,
#: ``forward_row*`` the forward choices, ``plain_row*`` are OE-DTW (smallest D, L not
#: kept); ``*_unit`` are for a diagonal weight of 1.
COST = 6
ratio_row = _row("ratio", False)
ratio_row_unit = _row("ratio", True)
forward_row = _row("forward", False)
forward_row_unit = _row("forward", True)
plain_row = _row("plain", False)
plain_row_unit = _row("plain", True)
