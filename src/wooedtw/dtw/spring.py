"""Subsequence DTW with a free start (SPRING), online: where in a stream a template fits.

`Spring` keeps, for one or several templates, the SPRING state of Sakurai, Faloutsos and
Yamamuro (2007): for every template frame j the cheapest path from any start frame s <= t
on template frame 0 to (t, j), with its start and the frame it reached a chosen template
frame. Each `push` is O(M K) for M template frames in all (the recursion is in
`wooedtw.dtw._spring`). A match is judged by its **ratio**: the accumulated cost over a
yardstick per template frame (by default j + 1, the mean local cost per template frame;
the monitor passes what a person standing still would cost, so a pose held still scores
about 1 and a good match near 0).

`subsequence` runs it over a whole stream and returns the best complete match.

Examples
--------
>>> import numpy as np
>>> from wooedtw.dtw import subsequence
>>> rest = np.tile([1.0, 0, 0, 0], (40, 2, 1))
>>> template = rest[:10].copy(); template[3:7, 0] = [0.8, 0.6, 0, 0]
>>> stream = rest.copy(); stream[23:27, 0] = [0.8, 0.6, 0, 0]
>>> m = subsequence(stream, template)
>>> (m.start <= 23, m.end >= 26, round(m.cost, 6))
(True, True, 0.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import as_rotations, as_weights
from . import _spring
from .alignment import reference_layout
from .online import bind_kernel


@dataclass(frozen=True)
class SubsequenceMatch:
    """The best complete match of a template in a stream (`subsequence`).

    Attributes
    ----------
    start, end : int
        First and last stream frame of the match.
    cost : float
        Its accumulated cost D (sum of the local costs along the path).
    ratio : float
        ``cost`` over the yardstick of the template's last frame (the mean local cost
        per template frame by default).
    """

    start: int
    end: int
    cost: float
    ratio: float


class Spring:
    """SPRING states of several templates against one stream, one frame per `push`.

    Parameters
    ----------
    templates : sequence of array_like, shape (m_v, K, 4)
        Unit quaternions (normalised on entry), the same joints K for all.
    weights : sequence of array_like, shape (K,), optional
        Non-negative joint weights per template (uniform by default).
    yardsticks : sequence of array_like, shape (m_v,), optional
        Per template frame j, what a match ending there is judged against: its ratio is
        ``D(t, j) / yardstick[j]`` (default ``j + 1``). Positive.
    first_frames : sequence of int, optional
        Per template, the template frame from which a match counts (``best_frame`` is at
        or after it) and whose stream frame of arrival is kept (`reached`); default 0.
    max_ratios : sequence of float, optional
        Per template, the ratio at or below which `push` reports it (default inf: the best
        template always).
    dtype : {numpy.float64, numpy.float32}, default float64
        Precision the templates are stored in. float64 equals the plain recursion bit for
        bit; float32 halves the memory swept per frame (the local cost about 30 % faster
        on 24 IMU templates, ``wooedtw bench``), the costs still summed in float64 from
        templates rounded to single precision (a relative error of about 1e-7 per
        channel). The monitor's detector uses float32: on the published physio-imu and
        UI-PRMD sessions its events are those of float64 (tested).
    prune : float, optional
        Drop every path whose cost exceeds this many times its template's whole
        yardstick (`yardsticks[v][-1]`): none of them can reach a ratio at or below `prune`
        any more, so every ratio at or below it (`best_ratio`, `end_ratio`, the chosen
        template where `max_ratios` are at or below it) and the starts and arrivals of
        those matches are exactly those without pruning, while the sweep skips the dead
        cells after each template's last live one. Ratios above it are reported as at
        least their value, or inf. None (the default): no pruning.

    Attributes
    ----------
    n_frames : int
        The stream frame after the newest pushed (frames pushed since the last `reset`,
        unless `push` was told their indices).
    after : int
        Matches must start after this stream frame (`forget`); -1 at first.
    onset_after : int
        `best_frame` and `best_ratio` count only matches that start after this frame too
        (e.g. after the frame a repetition followed now could end): the next repetition's
        onset, while the complete matches (`end_ratio`) keep counting from `after`.
    best_frame, best_ratio : ndarray, shape (V,)
        After a `push`, per template the frame j >= its first frame whose match (starting
        after `after`) has the lowest ratio, and that ratio (-1 and inf if none).
    end_ratio : ndarray, shape (V,)
        The ratio of each template's complete match ending at the newest frame (inf if it
        starts too early).
    seen : ndarray of bool, shape (K,)
        Which joints the next frame measures: a joint set False leaves the cost and the
        others are scaled up to the full weight, so ratios stay comparable. The caller may
        write it before each `push` (the monitor's rest-relative transform does).
    """

    def __init__(self, templates: Sequence, weights: Sequence | None = None, *,
                 yardsticks: Sequence | None = None, first_frames: Sequence[int] | None = None,
                 max_ratios: Sequence[float] | None = None, dtype=np.float64,
                 prune: float | None = None):
        self.dtype = np.dtype(dtype)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError(f"dtype: must be float32 or float64, got {self.dtype}")
        refs = [_unit(t, f"templates[{v}]") for v, t in enumerate(templates)]
        if not refs:
            raise ValueError("templates: need at least one")
        k = refs[0].shape[1]
        for v, r in enumerate(refs):
            if r.shape[1] != k:
                raise ValueError(f"templates[{v}]: {r.shape[1]} joints, templates[0] {k}")
        n_v = len(refs)
        ws = [as_weights(None if weights is None else weights[v], k, f"weights[{v}]")
              for v in range(n_v)]
        lengths = [r.shape[0] for r in refs]
        sticks = []
        for v, m in enumerate(lengths):
            s = (np.arange(1.0, m + 1) if yardsticks is None
                 else np.asarray(yardsticks[v], dtype=np.float64))
            if s.shape != (m,) or not (np.isfinite(s).all() and (s > 0).all()):
                raise ValueError(f"yardsticks[{v}]: expected {m} positive finite values")
            sticks.append(s)
        first = np.zeros(n_v, dtype=np.int64) if first_frames is None else np.asarray(
            first_frames, dtype=np.int64)
        if first.shape != (n_v,) or (first < 0).any() or (first >= lengths).any():
            raise ValueError(f"first_frames: one frame per template within its {lengths} "
                             "frames")
        factor = np.full(n_v, np.inf) if max_ratios is None else np.asarray(
            max_ratios, dtype=np.float64)
        if factor.shape != (n_v,) or np.isnan(factor).any():
            raise ValueError(f"max_ratios: expected {n_v} numbers")
        self.n_templates = n_v
        self.n_joints = k
        self.lengths = tuple(lengths)
        self.offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        self.weights = np.ascontiguousarray(np.stack(ws))
        self.first_frames = first
        self.max_ratios = factor
        self._refs = np.ascontiguousarray(np.concatenate(
            [reference_layout(r, w) for r, w in zip(refs, ws, strict=True)], axis=2),
            dtype=self.dtype)
        self._wsums = self.weights.sum(axis=1)
        self._sticks = np.concatenate(sticks)
        if prune is not None and not prune > 0:
            raise ValueError(f"prune: must be > 0 (a ratio), got {prune}")
        self.prune = prune
        # the cost above which a path is dead, per template, and how many of its cells
        # are alive (all, after a reset: the first frame sweeps everything)
        self._limit = (np.full(n_v, np.inf) if prune is None
                       else prune * np.array([s[-1] for s in sticks]))
        self._live = np.empty(n_v, dtype=np.int64)
        total = int(self.offsets[-1])
        self._acc = np.empty(total)
        self._d = np.empty(total)
        self._reach = np.empty(total, dtype=np.int64)
        self._start = np.empty(total, dtype=np.int64)
        self.best_frame = np.empty(n_v, dtype=np.int64)
        self.best_ratio = np.empty(n_v)
        self.end_ratio = np.empty(n_v)
        self.seen = np.ones(k, dtype=np.bool_)
        self._low = np.empty(1)
        self._frame_shape = (k, 4)
        # the arguments after `onset_after`, the same arrays on every frame
        self._bound = (self._refs, self._wsums, self.offsets, self._sticks, self._acc,
                       self._d, self._reach, self._start, self.first_frames,
                       self.best_frame, self.best_ratio, self.end_ratio, self.seen,
                       self.weights, self.max_ratios, self._low, self._limit, self._live)
        bind_kernel(self, "_step", _spring.step_all, ("spring", self.dtype.str))
        self.reset()

    def constants(self) -> tuple:
        """The arrays that never change after construction (the templates' layout, the
        yardsticks, weights, offsets, first frames and thresholds): what copies of this
        state may share."""
        return (self._refs, self._sticks, self.weights, self._wsums, self.offsets,
                self.first_frames, self.max_ratios, self._limit)

    def reset(self) -> None:
        """Start a new stream."""
        self.n_frames = 0
        self.after = -1
        self.onset_after = -1
        self._d.fill(np.inf)
        self._reach.fill(-1)
        self._start.fill(0)
        self._live[:] = self.lengths
        self.best_frame.fill(-1)
        self.best_ratio.fill(np.inf)
        self.end_ratio.fill(np.inf)
        self._low[0] = np.inf

    def push(self, frame, at: int | None = None) -> int:
        """Advance every template by the next stream frame (K, 4) of unit quaternions,
        `seen` marking the measured joints (not checked further: `push_checked` normalises
        and refuses NaN); return the template whose best ratio is lowest among those at or
        below their threshold (-1 if none).

        `at` is the frame's index in the stream when it differs from the number of frames
        pushed (a caller that skips frames, e.g. missing ones): starts and arrival frames
        are in those indices."""
        if not (type(frame) is np.ndarray and frame.dtype == np.float64
                and frame.flags.c_contiguous):
            frame = np.ascontiguousarray(frame, dtype=np.float64)
        if frame.shape != self._frame_shape:
            raise ValueError(f"frame: expected shape {self._frame_shape}, got {frame.shape}")
        t = self.n_frames if at is None else at
        chosen = self._step(frame, t, self.after, max(self.after, self.onset_after),
                            *self._bound)
        self.n_frames = t + 1
        return chosen

    def push_checked(self, frame, at: int | None = None) -> int:
        """`push` for any frame (K, 4): checked and normalised first (a NaN joint raises
        ValueError; use `seen` to leave joints out)."""
        f = as_rotations(frame, "frame", ndim=2)
        if f.shape != self._frame_shape:
            raise ValueError(f"frame: expected shape {self._frame_shape}, got {f.shape}")
        return self.push(f, at)

    def forget(self, after: int) -> None:
        """From now on a match must start after stream frame `after` (e.g. the end of a
        repetition just reported): every path is dropped."""
        self.after = int(after)
        self.onset_after = -1
        self._d.fill(np.inf)

    def drop_before(self, after: int) -> None:
        """From now on a match must start after stream frame `after`: the paths that
        started at or before it are dropped, those that started later are kept (a
        repetition that began right after the one that ended there)."""
        self.after = int(after)
        self.onset_after = -1
        self._d[self._start <= after] = np.inf

    @property
    def lowest(self) -> float:
        """The lowest best ratio of all templates after the newest `push`."""
        return float(self._low[0])

    def reached(self, v: int, j: int) -> int:
        """Stream frame at which the best path to template `v`'s frame `j` reached its
        first frame (`first_frames`); -1 before."""
        return int(self._reach[self.offsets[v] + j])

    def started(self, v: int, j: int) -> int:
        """Start frame of the best path to template `v`'s frame `j`."""
        return int(self._start[self.offsets[v] + j])

    def cost(self, v: int, j: int) -> float:
        """Accumulated cost D of the best path to template `v`'s frame `j` now."""
        return float(self._d[self.offsets[v] + j])


def _unit(x, name: str) -> np.ndarray:
    """Checked quaternions, normalised where they are not unit already (to 1e-12): unit
    input is taken bit for bit."""
    q = as_rotations(x, name, normalise=False)
    norm = np.sqrt(np.einsum("...c,...c->...", q, q))
    return q if np.abs(norm - 1.0).max() <= 1e-12 else np.ascontiguousarray(q / norm[..., None])


def _complete_matches(stream, template, weights, yardstick
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per stream frame, the complete match of `template` ending there: its ratio, start
    and cost D (inf where none), by `Spring` over the whole `stream`."""
    s = _unit(stream, "stream")
    m = as_rotations(template, "template").shape[0]
    sp = Spring([template], None if weights is None else [weights],
                yardsticks=None if yardstick is None else [yardstick], first_frames=[m - 1])
    if s.shape[1] != sp.n_joints:
        raise ValueError(f"stream has {s.shape[1]} joints but template has {sp.n_joints}")
    ratio = np.full(len(s), np.inf)
    start = np.zeros(len(s), dtype=np.int64)
    cost = np.full(len(s), np.inf)
    for t in range(len(s)):
        sp.push(s[t])
        ratio[t], start[t], cost[t] = sp.end_ratio[0], sp.started(0, m - 1), sp.cost(0, m - 1)
    return ratio, start, cost


def subsequence(stream, template, weights=None, yardstick=None) -> SubsequenceMatch:
    """The best complete match of `template` (m, K, 4) anywhere in `stream` (n, K, 4):
    subsequence DTW (steps (1,1), (1,0), (0,1), free start and end in the stream), by
    `Spring`. Ties go to the earliest end. `yardstick` (m,) as in `Spring` (default
    ``j + 1``: the ratio is the mean local cost per template frame)."""
    ratio, start, cost = _complete_matches(stream, template, weights, yardstick)
    t = int(np.argmin(ratio)) if len(ratio) else -1  # the first of the lowest
    if t < 0 or not ratio[t] < np.inf:
        return SubsequenceMatch(-1, -1, np.inf, np.inf)
    return SubsequenceMatch(int(start[t]), t, float(cost[t]), float(ratio[t]))


def best_matches(stream, template, n: int, weights=None, yardstick=None, *,
                 lengths: tuple[int, int] | None = None,
                 exclude: Sequence[tuple[int, int]] = (),
                 overlap: float = 0.1) -> list[SubsequenceMatch]:
    """The `n` best complete matches of `template` (m, K, 4) in `stream` (n, K, 4) that do
    not overlap: subsequence DTW as in `subsequence`, the match ending at each stream
    frame ranked by ratio and taken greedily, lowest first (the usual motif search).

    Parameters
    ----------
    n : int
        How many matches at most (fewer where no more fit).
    lengths : (int, int), optional
        Fewest and most stream frames a match may span (default m / 2 to 2 m: DTW alone
        would also take a stretch much shorter or longer than the template).
    exclude : sequence of (first, last)
        Stream frames (inclusive) a match must not overlap, e.g. the template's own.
    overlap : float, default 0.1
        Share of the shorter of two spans they may share (back-to-back executions meet
        at a frame or two) and still count as not overlapping.

    Returns
    -------
    list of SubsequenceMatch
        By ratio, lowest first.
    """
    if not (isinstance(n, (int, np.integer)) and n >= 0):
        raise ValueError(f"n: a count >= 0, got {n!r}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap: a share in [0, 1), got {overlap!r}")
    m = as_rotations(template, "template").shape[0]
    lo, hi = (max(1, m // 2), 2 * m) if lengths is None else lengths
    if not 1 <= lo <= hi:
        raise ValueError(f"lengths: need 1 <= fewest <= most, got {lengths!r}")
    ratio, start, cost = _complete_matches(stream, template, weights, yardstick)
    taken = [(int(a), int(b)) for a, b in exclude]
    out: list[SubsequenceMatch] = []

    def clashes(a: int, b: int) -> bool:
        for c, d in taken:
            shared = min(b, d) - max(a, c) + 1
            if shared > overlap * min(b - a + 1, d - c + 1):
                return True
        return False

    for t in np.argsort(ratio, kind="stable"):
        if len(out) >= n or not np.isfinite(ratio[t]):
            break
        a, b = int(start[t]), int(t)
        if lo <= b - a + 1 <= hi and not clashes(a, b):
            taken.append((a, b))
            out.append(SubsequenceMatch(a, b, float(cost[t]), float(ratio[t])))
    return out
