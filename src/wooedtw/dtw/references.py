"""Several references per action: their choice (k-medoids by DTW cost) and the online
alignment against all of them side by side, the estimate taken from the best fitting."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .online import OnlineAligner


def k_medoids(cost: np.ndarray, k: int, max_rounds: int = 100) -> list[int]:
    """Indices of `k` medoids of a symmetric cost matrix (n, n).

    Greedy start (PAM's BUILD: first the medoid, the item with the smallest summed cost,
    then each time the item that lowers the summed cost to the nearest medoid most), then
    alternating rounds (assign every item to its nearest medoid, make each cluster's
    medoid the member with the smallest summed cost to the others) until nothing changes.
    Deterministic: ties go to the lower index. ``k = 1`` is the medoid.
    """
    c = np.asarray(cost, dtype=np.float64)
    n = c.shape[0]
    if c.ndim != 2 or c.shape != (n, n):
        raise ValueError(f"cost: expected a square matrix, got shape {c.shape}")
    if not 1 <= k <= n:
        raise ValueError(f"k: must be in 1 .. {n} (the candidates), got {k}")
    chosen = [int(np.argmin(c.sum(axis=1)))]
    nearest = c[chosen[0]].copy()
    while len(chosen) < k:
        gain = np.minimum(nearest[None, :], c).sum(axis=1)
        gain[chosen] = np.inf
        best = int(np.argmin(gain))
        chosen.append(best)
        nearest = np.minimum(nearest, c[best])
    for _ in range(max_rounds):
        owner = np.argmin(c[:, chosen], axis=1)
        new = []
        for g, med in enumerate(chosen):
            members = np.flatnonzero(owner == g)
            if members.size == 0:  # cannot happen with distinct medoids, kept for safety
                new.append(med)
                continue
            within = c[np.ix_(members, members)].sum(axis=1)
            new.append(int(members[np.argmin(within)]))
        if new == chosen:
            break
        chosen = new
    return chosen


class MultiReferenceAligner:
    """Online alignment to several references at once; the estimate is the best fitting
    one's.

    Every `push` updates one `OnlineAligner` per reference (k times the work of one) and
    picks the reference with the smallest `OnlineAligner.normalized_distance`,
    ``D / (n + end + 1)``: the end cell's accumulated cost per input plus reference frame,
    which compares references of different lengths fairly.

    Parameters
    ----------
    references : sequence of array_like, each (m_r, K, 4)
        The references (same joints).
    weights : array_like, shape (K,), optional
        Joint weights, shared by all references.
    reference_segments : sequence of array_like, optional
        Segment labels per reference frame, one array per reference (enables `segment`).
    **kwargs
        Further `OnlineAligner` arguments (``path_weighting``, ``band``, ...); a `band`
        is applied to every reference with its own length.
    """

    def __init__(self, references: Sequence, weights=None, *, reference_segments=None,
                 **kwargs):
        if len(references) == 0:
            raise ValueError("references: is empty")
        segs = reference_segments if reference_segments is not None else [None] * len(
            references)
        if len(segs) != len(references):
            raise ValueError(f"reference_segments: expected {len(references)} arrays, got "
                             f"{len(segs)}")
        self.aligners = [OnlineAligner(r, weights, reference_segments=s, **kwargs)
                         for r, s in zip(references, segs, strict=True)]
        self.best = 0

    def reset(self) -> None:
        """Forget all pushed frames (start a new repetition)."""
        for al in self.aligners:
            al.reset()
        self.best = 0

    @property
    def n_frames(self) -> int:
        return self.aligners[0].n_frames

    def push(self, frame) -> int:
        """Add one input frame (K, 4); returns the best fitting reference's frame matching
        it (`best` says which reference)."""
        best, best_fit = 0, np.inf
        for r, al in enumerate(self.aligners):
            al.push(frame)
            fit = al.normalized_distance
            if fit < best_fit:
                best, best_fit = r, fit
        self.best = best
        return self.aligners[best].end

    @property
    def distances(self) -> np.ndarray:
        """`OnlineAligner.normalized_distance` of every reference for the frames so far."""
        return np.array([al.normalized_distance for al in self.aligners])

    @property
    def aligner(self) -> OnlineAligner:
        """The best fitting reference's aligner."""
        return self.aligners[self.best]

    @property
    def end(self) -> int:
        return self.aligner.end

    @property
    def progress(self) -> float:
        return self.aligner.progress

    def segment(self):
        """Segment label of the newest input frame, from the best fitting reference."""
        return self.aligner.segment()

    def path(self) -> np.ndarray:
        """Warping path of the frames so far to the best fitting reference."""
        return self.aligner.path()
