"""`OnlineAligner`: WOOE-DTW one input frame at a time, for live use."""

from __future__ import annotations

import numba
import numpy as np

from .._checks import as_diagonal_weight, as_rotations, as_weights
from . import _kernels as K
from .alignment import Alignment, Band, band_args, check_backtrace, reference_layout, trace_shift

_ERRORS = {-1: "contains NaN or inf", -2: "has a zero-length quaternion"}


#: Compiled entry points by (kernel, precision): the argument types depend on nothing else,
#: so a new aligner finds them here instead of resolving them again on its first calls.
_ENTRY_POINTS: dict = {}


def _entry_point(dispatcher, args, key=None):
    """The compiled entry point of `dispatcher` for the types of `args`.

    The aligner calls its kernels with arguments whose types never change (the frame is
    always C-contiguous float64 (K, 4)), so calling the entry point directly skips the
    dispatcher's per-call type resolution (about 0.5 us for 12 arguments)."""
    compiled = dispatcher.overloads.get(tuple(numba.typeof(a) for a in args))
    if compiled is None:
        return dispatcher
    if key is not None:
        _ENTRY_POINTS[key] = compiled.entry_point
    return compiled.entry_point


def bind_kernel(owner, name: str, dispatcher, key=None) -> None:
    """Set ``owner.<name>`` to call numba `dispatcher`: on the first call through it
    (which compiles or loads the kernel), then through its compiled entry point for the
    types of that call's arguments, which must not change (`_entry_point`). With `key`,
    an entry point another owner found under that key is taken at once."""
    if key is not None and key in _ENTRY_POINTS:
        setattr(owner, name, _ENTRY_POINTS[key])
        return
    setattr(owner, name, _FirstCall(owner, name, dispatcher, key))


class _FirstCall:
    """An owner's kernel attribute before its first call: the call compiles or loads the
    kernel and puts its entry point in the attribute. A deep copy of the owner (e.g.
    `wooedtw.live.Monitor.spawn`) gets one bound to the copy."""

    __slots__ = ("owner", "name", "dispatcher", "key")

    def __init__(self, owner, name: str, dispatcher, key):
        self.owner, self.name, self.dispatcher, self.key = owner, name, dispatcher, key

    def __call__(self, *args):
        out = self.dispatcher(*args)
        setattr(self.owner, self.name, _entry_point(self.dispatcher, args, self.key))
        return out

    def __deepcopy__(self, memo):
        return _FirstCall(memo.get(id(self.owner), self.owner), self.name, self.dispatcher,
                          self.key)


class OnlineAligner:
    """Align a growing input to a fixed reference, one frame per `push`.

    Each `push` computes only the new row of the local cost M, the accumulated cost D and
    the path length L: O(m K) work, independent of how many frames came before. The
    estimate it returns (reference frame matching the newest input frame) and `path` equal
    ``align(frames so far, reference, ..., open_end=True)`` exactly, for every prefix.
    Memory grows by m bytes (one step code per reference frame) and 8 bytes per pushed
    frame; D and L are kept for the newest two rows only.

    Parameters
    ----------
    reference : array_like, shape (m, K, 4)
        Reference movement as unit quaternions (w, x, y, z); normalised on entry.
    weights : array_like, shape (K,), optional
        Non-negative joint weights (uniform by default).
    path_weighting : bool, default False
        WOOE-DTW's path-length weighted recursion (see `align`).
    diagonal_weight : float, default 1.0
        Factor on the local cost of diagonal steps.
    backtrace : {"ratio", "steps"}, default "ratio"
        Backtrace rule of `path` (see `align`).
    reference_segments : array_like, shape (m,), optional
        Segment label per reference frame; enables `segment` (online segmentation).
    dtype : {numpy.float64, numpy.float32}, default float64
        Precision of the local cost. float64 equals `align` bit for bit; float32 stores the
        reference in single precision, which halves the memory swept per frame (`push` about
        25 % faster, see ``wooedtw bench``), at a cost error of about 1e-7 per joint (D and L
        stay float64). Where that rounding decides a near-tie the path can differ from
        `align`.

    Examples
    --------
    >>> import numpy as np, wooedtw
    >>> ref = np.zeros((50, 3, 4)); ref[..., 0] = 1.0
    >>> al = wooedtw.OnlineAligner(ref)
    >>> al.push(ref[0])
    0
    """

    def __init__(self, reference, weights=None, *, path_weighting=False, diagonal_weight=1.0,
                 backtrace="ratio", reference_segments=None, dtype=np.float64,
                 band: Band | None = None):
        r = as_rotations(reference, "reference")
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError(f"dtype: must be float32 or float64, got {self.dtype}")
        self.n_joints = r.shape[1]
        self.n_reference = r.shape[0]
        self.weights = as_weights(weights, self.n_joints)
        self._ref = reference_layout(r, self.weights).astype(self.dtype)
        self._wsum = float(self.weights.sum())
        self.path_weighting = bool(path_weighting)
        self.diagonal_weight = as_diagonal_weight(diagonal_weight)
        self.backtrace = check_backtrace(backtrace)
        self._shift = trace_shift(self.path_weighting, self.backtrace)
        self.band = band
        self._band = band_args(band, self.n_reference)
        self.reference_segments = (
            None if reference_segments is None else np.asarray(reference_segments)
        )
        if self.reference_segments is not None and self.reference_segments.shape != (
            self.n_reference,
        ):
            raise ValueError(
                f"reference_segments: expected {self.n_reference} labels, "
                f"got shape {self.reference_segments.shape}"
            )
        self._frame_shape = (self.n_joints, 4)
        bind_kernel(self, "_kernel", K.push, ("push", self.dtype.str))
        bind_kernel(self, "_trace", K.backtrace, ("backtrace",))
        # D and L of the newest two rows only (row i in slot i % 2), then scratch: the
        # recursion reads one row back and the backtrace reads the step codes, so older rows
        # of D and L would only stream through the caches and evict the reference and codes
        self._rows = np.zeros((8, self.n_reference))
        self._dl = self._rows[:4].reshape(2, 2, self.n_reference)
        self._work = np.empty(4 * self.n_joints + self.n_reference, dtype=self.dtype)
        self.reset()

    def __setstate__(self, state: dict) -> None:
        # a deep copy copies `_dl` apart from `_rows`: make it a view of the copy's again
        self.__dict__.update(state)
        self._dl = self._rows[:4].reshape(2, 2, self.n_reference)

    def constants(self) -> tuple:
        """The arrays that never change after construction (the reference's layout, the
        weights, the segment labels): what copies of this aligner may share."""
        return tuple(x for x in (self._ref, self.weights, self.reference_segments)
                     if x is not None)

    def reset(self, capacity: int = 256) -> None:
        """Forget all pushed frames (start a new repetition).

        Buffers for `capacity` frames are kept from earlier use where they suffice, so a
        live loop does not pay for fresh memory; they grow by doubling when needed.
        """
        self.n_frames = 0
        if getattr(self, "_capacity", 0) < capacity:
            self._allocate(capacity)

    def _allocate(self, capacity: int) -> None:
        m = self.n_reference
        old = {name: getattr(self, name, None) for name in ("_step", "_est")}
        shapes = {"_step": ((capacity, m), np.uint8),
                  "_est": ((capacity,), np.int64)}
        for name, (shape, dtype) in shapes.items():
            # filled, not just allocated: touching every page now keeps first-touch page
            # faults (microseconds each) out of `push`
            new = np.empty(shape, dtype=dtype)
            new.fill(0)
            if old[name] is not None and self.n_frames:
                new[: self.n_frames] = old[name][: self.n_frames]
            setattr(self, name, new)
        self._capacity = capacity
        self._bound = (self._ref, self._rows, self._work, self._step, self._est, self._wsum,
                       self.diagonal_weight, self.path_weighting, self._band)

    def push(self, frame) -> int:
        """Add one input frame (K, 4) and return the reference frame matching it now."""
        f = np.ascontiguousarray(frame, dtype=np.float64)
        if f.shape != self._frame_shape:
            raise ValueError(f"frame: expected shape ({self.n_joints}, 4), got {f.shape}")
        i = self.n_frames
        if i == self._capacity:
            self._allocate(2 * i)
        # the kernel records the estimate itself; arguments are bound once per buffer
        j = self._kernel(f, *self._bound, i)
        if j < 0:
            raise ValueError(f"frame: {_ERRORS[j]}")
        self.n_frames = i + 1
        self._end = j
        return j

    def _need_frames(self) -> None:
        if self.n_frames == 0:
            raise ValueError("no frames pushed yet")

    @property
    def estimates(self) -> np.ndarray:
        """Estimate returned by each `push` so far (the online alignment), shape (n,)."""
        return self._est[: self.n_frames].copy()

    @property
    def end(self) -> int:
        """Reference frame matched to the newest input frame."""
        self._need_frames()
        return self._end

    @property
    def end_cost(self) -> float:
        """Accumulated cost D at the end cell (the newest frame's estimate)."""
        self._need_frames()
        return float(self._dl[0, (self.n_frames - 1) % 2, self._end])

    @property
    def normalized_distance(self) -> float:
        """How well the reference fits the frames so far: ``D / (n + end + 1)``, the end
        cell's cost per input plus reference frame (dtw-python's symmetric normalisation;
        comparable across references of different lengths and across recursions)."""
        return self.end_cost / (self.n_frames + self._end + 1)

    @property
    def progress(self) -> float:
        """How far through the reference the input is, in [0, 1]."""
        return self.end / max(self.n_reference - 1, 1)

    def segment(self):
        """Reference segment label of the newest input frame (online segmentation)."""
        if self.reference_segments is None:
            raise ValueError("reference_segments: not given to OnlineAligner")
        return self.reference_segments[self.end]

    def path(self) -> np.ndarray:
        """Full warping path of the frames so far, (P, 2), as `align` returns it."""
        self._need_frames()
        return self._trace(self._step, self.n_frames - 1, self._end, self._shift)

    def alignment(self) -> Alignment:
        """Path, end, cost and length of the frames so far, as `align` returns them."""
        path = self.path()
        slot, j = (self.n_frames - 1) % 2, self.end
        total = int(self._dl[1, slot, j]) if self.path_weighting else len(path)
        return Alignment(path=path, end=j, cost=float(self._dl[0, slot, j]), length=total)
