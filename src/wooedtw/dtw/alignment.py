"""Offline DTW, Open-End DTW, path-length weighting and diagonal penalty: `align`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_diagonal_weight, as_rotations, as_weights, same_joints
from . import _kernels as K

BACKTRACES = ("ratio", "steps")


@dataclass(frozen=True)
class Alignment:
    """The result of `align`.

    Attributes
    ----------
    path : ndarray of int64, shape (P, 2)
        Pairs (query frame, reference frame) from (0, 0) to (n - 1, end), monotone and
        contiguous in both coordinates.
    end : int
        Reference frame matched to the last query frame (Omega of open-end DTW).
    cost : float
        Accumulated cost D at the end cell, not divided by the path length.
    length : int
        Path length L at the end cell as counted by the recursion (for path-length
        weighting the length of the forward-optimal path; otherwise ``len(path)``).
    """

    path: np.ndarray
    end: int
    cost: float
    length: int

    @property
    def normalized_cost(self) -> float:
        """``cost / length``, the quantity path-length weighting minimises."""
        return self.cost / self.length


#: kernel arguments of "no band"
NO_BAND = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class Band:
    """A Sakoe-Chiba-like window for open-end alignment, from elapsed time alone.

    The classic band needs both lengths; online the input's length is unknown. This band
    assumes the input runs at the reference's typical tempo within a factor `speed`: input
    frame ``i`` (0-based) of a reference with ``m`` frames may match reference frames
    ``lo(i) <= j <= hi(i)``, ::

        a = m / (typical_frames * speed)       # slowest progress per input frame
        b = m * speed / typical_frames         # fastest
        w = max(width * m, b + 1)              # slack, frames (b + 1 keeps it connected)
        lo(i) = min(m - 1, max(0, ceil(a * i - w)))
        hi(i) = min(m - 1, floor(b * i + w))

    a cone from the first cell: it depends only on ``i``, so the online recursion stays
    O(m K) per frame and equals the offline one. Past the reference's end the last frame
    stays allowed, so an input slower than ``speed`` allows is held at the end frames
    rather than lost.

    Parameters
    ----------
    typical_frames : float
        Frames a typical execution of the movement takes (e.g. the median length of the
        training recordings).
    speed : float, default 1.5
        Largest tempo ratio allowed either way (> 1).
    width : float, default 0.05
        Slack around the cone as a share of the reference's frames.
    """

    typical_frames: float
    speed: float = 1.5
    width: float = 0.05

    def __post_init__(self):
        if not self.typical_frames > 0:
            raise ValueError(f"band: typical_frames must be > 0, got {self.typical_frames!r}")
        if not self.speed >= 1:
            raise ValueError(f"band: speed must be >= 1, got {self.speed!r}")
        if not self.width >= 0:
            raise ValueError(f"band: width must be >= 0, got {self.width!r}")

    def kernel_args(self, m: int) -> np.ndarray:
        """``(a, b, w)`` of a reference with `m` frames, as the kernels take them."""
        b = m * self.speed / self.typical_frames
        return np.array([m / (self.typical_frames * self.speed), b,
                         max(self.width * m, b + 1.0)])

    def limits(self, i: int, m: int) -> tuple[int, int]:
        """``(lo(i), hi(i))``: the reference frames input frame `i` may match."""
        lo, hi = K.band_limits(i, m, self.kernel_args(m))
        return int(lo), int(hi)


def band_args(band: Band | None, m: int) -> np.ndarray:
    if band is None:
        return NO_BAND
    if not isinstance(band, Band):
        raise ValueError(f"band: expected a wooedtw.Band or None, got {type(band).__name__}")
    return band.kernel_args(m)


def reference_layout(reference: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Joint-major copy (K, 4, m) of a checked reference (m, K, 4) for the row kernel,
    each joint scaled by its weight when `weights` is given."""
    layout = reference.transpose(1, 2, 0)
    if weights is not None:
        layout = layout * weights[:, None, None]
    return np.ascontiguousarray(layout)


def check_backtrace(backtrace: str) -> str:
    if backtrace not in BACKTRACES:
        raise ValueError(f"backtrace: must be one of {BACKTRACES}, got {backtrace!r}")
    return backtrace


def trace_shift(path_weighting: bool, backtrace: str) -> int:
    """Bit offset of the step codes that the chosen backtrace rule follows."""
    return K.SHIFT["ratio" if path_weighting and backtrace == "ratio" else "steps"]


def align(
    query,
    reference,
    weights=None,
    *,
    open_end: bool = True,
    path_weighting: bool = False,
    diagonal_weight: float = 1.0,
    backtrace: str = "ratio",
    band: Band | None = None,
) -> Alignment:
    """Align a query movement (or a prefix of it) to a reference movement.

    Parameters
    ----------
    query : array_like, shape (n, K, 4)
        Joint rotations of the input as quaternions (w, x, y, z). Non-unit quaternions are
        normalised; NaN, inf and zero-length quaternions raise ValueError.
    reference : array_like, shape (m, K, 4)
        Joint rotations of the reference movement, same joints as `query`.
    weights : array_like, shape (K,), optional
        Non-negative joint weights w_d of the local cost
        ``M(i, j) = sum_d w_d (1 - |q_i,d . r_j,d|)``; uniform (all ones) by default.
    open_end : bool, default True
        Open-End DTW (Tormene et al. 2009): the query may correspond to a prefix of the
        reference and the path ends at ``argmin_j D(n-1, j)`` (or ``D / L`` with path-length
        weighting). ``False`` gives offline DTW ending at (n - 1, m - 1).
    path_weighting : bool, default False
        WOOE-DTW's recursion: of the predecessors (k, l) take the one with the smallest
        ``(D(k, l) + M(i, j)) / (L(k, l) + 1)``; L counts the cells of the chosen path.
    diagonal_weight : float, default 1.0
        Factor on the local cost of a diagonal step (Dixon 2005 uses 2). ``D(0, 0) = M(0, 0)``
        whatever the factor, as in dtw-python.
    backtrace : {"ratio", "steps"}, default "ratio"
        Only with `path_weighting`. ``"ratio"`` is the paper's rule: from each cell step to
        the predecessor with the smallest ``D / L``, which need not retrace the forward choices
        that produced L. ``"steps"`` follows the stored forward choices, so the returned path
        is the one whose length L and cost D the recursion computed. Without path weighting
        both are the forward choices (as in dtw-python).
    band : Band, optional
        Only with `open_end`: restrict the path to the band's window (see `Band`).

    Returns
    -------
    Alignment
        The warping path, its end frame, cost and length.

    Notes
    -----
    Steps are (1, 1), (1, 0), (0, 1); ties go to the diagonal, then the reference step
    (i, j-1), then the query step (i-1, j), as dtw-python's ``symmetric1``.

    Examples
    --------
    >>> import numpy as np, wooedtw
    >>> ref = np.zeros((5, 2, 4)); ref[..., 0] = 1.0
    >>> wooedtw.align(ref[:3], ref).end
    0
    """
    # The query is normalised frame by frame inside the kernel, exactly as
    # OnlineAligner.push does, so that online and batch results agree bit for bit.
    q = as_rotations(query, "query", normalise=False)
    r = as_rotations(reference, "reference")
    same_joints(q, r)
    w = as_weights(weights, r.shape[1])
    diag_w = as_diagonal_weight(diagonal_weight)
    check_backtrace(backtrace)
    n, m = q.shape[0], r.shape[0]
    if band is not None and not open_end:
        raise ValueError("band: is for open-end alignment (open_end=True)")
    d = np.empty((n, m))
    length = np.empty((n, m))
    step = np.empty((n, m), dtype=np.uint8)
    last_best = K.forward(q, float(w.sum()), reference_layout(r, w), d, length, step, diag_w,
                          bool(path_weighting), np.empty((4, m)), np.empty(q.shape[1:]),
                          band_args(band, m))
    end = last_best if open_end else m - 1
    path = K.backtrace(step, n - 1, end, trace_shift(path_weighting, backtrace))
    total = int(length[n - 1, end]) if path_weighting else len(path)
    return Alignment(path=path, end=int(end), cost=float(d[n - 1, end]), length=total)


def local_cost(query, reference, weights=None) -> np.ndarray:
    """Local cost matrix ``M(i, j) = sum_d w_d (1 - |q_i,d . r_j,d|)``.

    Parameters
    ----------
    query : array_like, shape (n, K, 4)
        Quaternions (w, x, y, z); normalised, NaN/inf/zero-length rejected.
    reference : array_like, shape (m, K, 4)
    weights : array_like, shape (K,), optional
        Non-negative joint weights, uniform by default.

    Returns
    -------
    ndarray of float64, shape (n, m)
        Invariant to the sign of every quaternion; 0 where the frames agree.
    """
    q = as_rotations(query, "query", normalise=False)
    r = as_rotations(reference, "reference")
    same_joints(q, r)
    w = as_weights(weights, r.shape[1])
    out = np.empty((q.shape[0], r.shape[0]))
    K.cost_matrix(q, float(w.sum()), reference_layout(r, w), out, np.empty(q.shape[1:]))
    return out
