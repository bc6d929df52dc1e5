"""The unannotated executions of a recording that holds several of each kind: a template
session of three executions per execution type, one of each annotated (physio-imu's
layout), gives the other two of each type, found from the annotated one alone.

The rule: every annotated execution is matched over the whole recording by subsequence
DTW (`wooedtw.dtw.best_matches`: the best non-overlapping matches, half to twice the
annotated execution's length, none on an annotated one). Each match is then named by the
type rule the monitor names a repetition with (`MonitorConfig.type_cost`): of the
annotated executions of its label, the one with the least ``|log(n / m)| + type_cost *
log(c)`` (n, m the match's and the annotated execution's frames, c the DTW cost per path
step between them), since DTW alone cannot tell a too-fast execution from a correct one. A
match named after another annotated execution than the one that found it is dropped (that
one finds it too); the rest are taken by that score, lowest first, without overlap, up to
`per_kind` per annotated execution.
"""

from __future__ import annotations

import numpy as np

from ..dtw.alignment import align
from ..dtw.spring import best_matches
from .annotations import Annotations

#: share of the shorter of two executions they may share (back to back, they meet)
OVERLAP = 0.1


def type_score(frames: np.ndarray, anchor: np.ndarray, weights: np.ndarray | None,
               type_cost: float) -> float:
    """``|log(n / m)| + type_cost * log(c)`` of `frames` (n, K, 4) against `anchor`
    (m, K, 4): the tempo from the lengths, the shape and amplitude from the DTW cost."""
    score = abs(np.log(len(frames) / len(anchor)))
    if type_cost:
        c = align(frames, anchor, weights, open_end=False).normalized_cost
        score += type_cost * np.log(max(c, 1e-9))
    return float(score)


def other_executions(frames: np.ndarray, notes: Annotations, per_kind: int = 2,
                     weights: np.ndarray | None = None, type_cost: float = 0.3
                     ) -> Annotations:
    """The executions of `frames` (T, C, 4) like the annotated ones (`notes`), by the rule
    of the module docstring.

    Parameters
    ----------
    frames : ndarray, shape (T, C, 4)
        The whole recording's channels (unit quaternions, lifted vectors).
    notes : Annotations
        The annotated executions, each with its label and type.
    per_kind : int, default 2
        How many more executions to find per annotated one (fewer where no more fit).
    weights : ndarray, shape (C,), optional
        Channel weights of the cost (uniform by default).
    type_cost : float, default 0.3
        The type rule's weight of the DTW cost (the monitor's default).

    Returns
    -------
    Annotations
        The executions found, in time order, each with the label and type of the
        annotated execution that found it (none of the annotated ones).
    """
    x = np.asarray(frames, dtype=np.float64)
    if x.ndim != 3 or x.shape[2] != 4:
        raise ValueError(f"frames: expected shape (T, C, 4), got {x.shape}")
    if not isinstance(per_kind, (int, np.integer)) or per_kind < 0:
        raise ValueError(f"per_kind: a count >= 0, got {per_kind!r}")
    if not 0 <= type_cost <= 100:
        raise ValueError(f"type_cost: must be in [0, 100], got {type_cost}")
    n = len(notes)
    spans = [(int(notes.first[k]), int(notes.last[k])) for k in range(n)]
    for k, (a, b) in enumerate(spans):
        if not 0 <= a < b < len(x):
            raise ValueError(f"notes: execution {k} ({a}..{b}) is not within the "
                             f"{len(x)} frames")
    anchors = [x[a:b + 1] for a, b in spans]
    found = []  # (score, first, last, anchor)
    for k in range(n):
        kin = [u for u in range(n) if notes.label[u] == notes.label[k]]
        for m in best_matches(x, anchors[k], 2 * per_kind + 2, weights, exclude=spans,
                              overlap=OVERLAP):
            piece = x[m.start:m.end + 1]
            scores = {u: type_score(piece, anchors[u], weights, type_cost) for u in kin}
            if min(scores, key=scores.get) == k:
                found.append((scores[k], m.start, m.end, k))
    taken, count = [], [0] * n
    for _, a, b, k in sorted(found):
        if count[k] < per_kind and all(
                min(b, d) - max(a, c) + 1 <= OVERLAP * min(b - a + 1, d - c + 1)
                for c, d, _ in taken):
            taken.append((a, b, k))
            count[k] += 1
    taken.sort()
    kinds = notes.kind
    return Annotations(np.array([a for a, _, _ in taken], dtype=np.int64),
                       np.array([b for _, b, _ in taken], dtype=np.int64),
                       tuple(notes.label[k] for _, _, k in taken),
                       tuple(kinds[k] for _, _, k in taken) if kinds else (),
                       tuple(notes.side[k] for _, _, k in taken) if notes.side else ())
