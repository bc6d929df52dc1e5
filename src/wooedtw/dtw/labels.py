"""What an alignment says about segments: quality, label transfer and warping."""

from __future__ import annotations

import numpy as np

from .._checks import as_labels


def _checked_path(path) -> np.ndarray:
    p = np.asarray(path)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] == 0:
        raise ValueError(f"path: expected a (P, 2) array of frame pairs, got shape {p.shape}")
    if not np.issubdtype(p.dtype, np.integer):
        raise ValueError(f"path: expected integer frame indices, got dtype {p.dtype}")
    if (p < 0).any():
        raise ValueError("path: frame indices must be non-negative")
    return p


def alignment_quality(path, query_segments, reference_segments) -> float:
    """Share of the frame pairs on `path` whose segment labels agree.

    Parameters
    ----------
    path : array_like of int, shape (P, 2)
        (query frame, reference frame) pairs, e.g. ``align(...).path``.
    query_segments : array_like, shape (n,)
        Segment label of every query frame (at least up to the last one on the path).
    reference_segments : array_like, shape (m,)
        Segment label of every reference frame.

    Returns
    -------
    float
        Quality in [0, 1]; the paper's alignment error (eq. 5) is ``1 - quality``.
    """
    p = _checked_path(path)
    qs = np.asarray(query_segments)
    rs = np.asarray(reference_segments)
    if qs.ndim != 1 or p[:, 0].max() >= qs.shape[0]:
        raise ValueError(
            f"query_segments: need a label for query frame {p[:, 0].max()}, got shape {qs.shape}"
        )
    if rs.ndim != 1 or p[:, 1].max() >= rs.shape[0]:
        raise ValueError(
            f"reference_segments: need a label for reference frame {p[:, 1].max()}, "
            f"got shape {rs.shape}"
        )
    return float(np.mean(qs[p[:, 0]] == rs[p[:, 1]]))


def transfer_labels(path, reference_segments, n_query: int | None = None) -> np.ndarray:
    """Reference segment label of every query frame (label transfer).

    Where the path matches a query frame to several reference frames, the last of them
    (the furthest the movement had got) gives the label.

    Returns
    -------
    ndarray, shape (n_query,)
        ``n_query`` defaults to the last query frame on the path plus one.
    """
    p = _checked_path(path)
    rs = np.asarray(reference_segments)
    n = int(p[:, 0].max()) + 1 if n_query is None else int(n_query)
    if n != int(p[:, 0].max()) + 1:
        raise ValueError(f"n_query: path covers {int(p[:, 0].max()) + 1} query frames, not {n}")
    as_labels(rs, rs.shape[0], "reference_segments")
    last = np.empty(n, dtype=np.int64)
    last[p[:, 0]] = p[:, 1]  # later pairs overwrite earlier ones
    return rs[last]


def warp_indices(path) -> np.ndarray:
    """For each reference frame 0 .. end, the first query frame matched to it."""
    p = _checked_path(path)
    end = int(p[:, 1].max())
    idx = np.full(end + 1, -1, dtype=np.int64)
    for qi, rj in p[::-1]:  # reversed, so the first match wins
        idx[rj] = qi
    return idx


def warp(query, path) -> np.ndarray:
    """The query resampled to the reference's timing: ``query[warp_indices(path)]``."""
    return np.asarray(query)[warp_indices(path)]
