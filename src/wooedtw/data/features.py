"""Derived per-frame features that ride on the quaternion cost: how each joint is turning,
and a low-dimensional pose (principal components).

Derivative DTW (Keogh and Pazzani 2001) compares how signals change, not only where they
are. For joint rotations the change is a rotation too: `with_turning` appends, for every
joint, a pseudo-joint holding the rotation from `lag` frames ago to now,
``q_{t-lag}^-1 q_t``, its angle multiplied by `gain` (at most a half turn) so that it
weighs like a pose difference. It is causal (frame t uses frames t-lag and t only; the
first frames use the first one) and invariant to the quaternion sign, and the study's
cost, kernels and CMA-ES then treat it like any joint: the optimised weights decide the
mix of pose and turning per joint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from .recording import Dataset
from .rotations import from_wxyz, to_wxyz

SUFFIX = " turning"


def turning(rotations: np.ndarray, lag: int, gain: float) -> np.ndarray:
    """Per frame and joint the rotation over the last `lag` frames, angle times `gain`
    (frames before `lag` turn from the first frame), as unit quaternions (T, K, 4)."""
    q = np.asarray(rotations, dtype=np.float64)
    if lag < 1 or not gain > 0:
        raise ValueError(f"turning: lag must be >= 1 frame and gain > 0, got {lag}, {gain}")
    t, k = q.shape[:2]
    before = np.maximum(np.arange(t) - lag, 0)
    rel = from_wxyz(q[before].reshape(-1, 4)).inv() * from_wxyz(q.reshape(-1, 4))
    v = rel.as_rotvec() * gain
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    v *= np.minimum(1.0, 0.999 * np.pi / np.maximum(norm, 1e-300))  # never past a half turn
    scaled = type(rel).from_rotvec(v)
    return to_wxyz(scaled).reshape(t, k, 4)


def lag_frames(lag_s: float, frame_rate: float) -> int:
    """The turning's lag in frames: ``round(lag_s * frame_rate)``, at least 1."""
    return max(1, int(round(lag_s * frame_rate)))


class TurningStream:
    """`turning` one frame at a time, for live use: `push` takes a frame (K, 4) and
    returns it with its K turning pseudo-joints appended (2 K, 4), equal to the batch
    `turning` of the frames so far (the first `lag` frames turn from the first frame).

    Parameters
    ----------
    lag : int
        Frames back (`lag_frames`).
    gain : float
        Factor on the turning angle (capped below a half turn).
    """

    def __init__(self, lag: int, gain: float):
        if lag < 1 or not gain > 0:
            raise ValueError(f"turning: lag must be >= 1 frame and gain > 0, got {lag}, "
                             f"{gain}")
        self.lag, self.gain = int(lag), float(gain)
        self.reset()

    def reset(self) -> None:
        """Forget the frames seen (a new stream)."""
        self._ring: list[np.ndarray] = []
        self._n = 0

    def push(self, frame) -> np.ndarray:
        q = np.asarray(frame, dtype=np.float64)
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
        if self._n < self.lag:
            self._ring.append(q)
            before = self._ring[0]
        else:
            before = self._ring[self._n % self.lag]
            self._ring[self._n % self.lag] = q
        self._n += 1
        out = np.empty((2 * q.shape[0], 4))
        _turn(before, q, self.gain, out)
        return out


@njit(cache=True)
def _turn(before, q, gain, out):
    """The frame and its turning pseudo-joints into ``out`` (2 K, 4): per joint
    ``conj(before) q`` (Hamilton product, scalar first), the short way round, its angle
    times `gain` capped below a half turn, as `turning` computes it with scipy."""
    k = q.shape[0]
    for d in range(k):
        w0, x0, y0, z0 = before[d, 0], -before[d, 1], -before[d, 2], -before[d, 3]
        w1, x1, y1, z1 = q[d, 0], q[d, 1], q[d, 2], q[d, 3]
        w = w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1
        x = w0 * x1 + w1 * x0 + y0 * z1 - z0 * y1
        y = w0 * y1 + w1 * y0 + z0 * x1 - x0 * z1
        z = w0 * z1 + w1 * z0 + x0 * y1 - y0 * x1
        if w < 0.0:
            w, x, y, z = -w, -x, -y, -z
        s = np.sqrt(x * x + y * y + z * z)
        angle = min(gain * 2.0 * np.arctan2(s, w), 0.999 * np.pi)
        f = np.sin(0.5 * angle) / max(s, 1e-300)
        for c in range(4):
            out[d, c] = q[d, c]
        out[k + d, 0] = np.cos(0.5 * angle)
        out[k + d, 1] = x * f
        out[k + d, 2] = y * f
        out[k + d, 3] = z * f


@njit(cache=True)
def _rotvec_frame(q, out):
    """Rotation vectors of one frame's joints (K, 4) side by side into ``out`` (3 K,), as
    scipy's ``as_rotvec`` (the short way round)."""
    for d in range(q.shape[0]):
        w, x, y, z = q[d, 0], q[d, 1], q[d, 2], q[d, 3]
        n = np.sqrt(w * w + x * x + y * y + z * z)
        w, x, y, z = w / n, x / n, y / n, z / n
        if w < 0.0:
            w, x, y, z = -w, -x, -y, -z
        s = np.sqrt(x * x + y * y + z * z)
        angle = 2.0 * np.arctan2(s, w)
        # angle / sin(angle / 2), with its series near 0 (as scipy)
        f = angle / s if s > 1e-7 else 2.0 + angle * angle / 12.0
        out[3 * d] = x * f
        out[3 * d + 1] = y * f
        out[3 * d + 2] = z * f


def with_turning(ds: Dataset, lag_s: float = 0.1, gain: float = 4.0,
                 joints: Sequence[str] | None = None) -> Dataset:
    """The data set with a turning pseudo-joint (`turning`) appended per joint (or per
    joint in `joints`), named '<joint> turning'; a held (unmeasured) frame of a joint
    makes its turning unmeasured too."""
    names = list(joints) if joints is not None else list(ds.joint_names)
    unknown = [j for j in names if j not in ds.joint_names]
    if unknown:
        raise ValueError(f"features.turning.joints: unknown joints {unknown}")
    idx = [ds.joint_names.index(j) for j in names]
    recs = []
    for r in ds:
        lag = lag_frames(lag_s, r.frame_rate)
        extra = turning(r.rotations[:, idx], lag, gain)
        missing = None
        if r.missing is not None:
            held = np.asarray(r.missing)[:, idx]
            before = np.maximum(np.arange(r.n_frames) - lag, 0)
            missing = np.concatenate([r.missing, held | held[before]], axis=1)
        recs.append(replace(r, rotations=np.concatenate([r.rotations, extra], axis=1),
                            missing=missing))
    return replace(ds, joint_names=tuple(ds.joint_names) + tuple(j + SUFFIX for j in names),
                   recordings=tuple(recs))


#: name of the i-th (1-based) principal component's pseudo-joint
PC = "pc{}"


@dataclass(frozen=True)
class PosePCA:
    """A low-dimensional pose (Heloir et al. 2006): principal components of the joints'
    rotation vectors, fit on training frames, each component's score carried as the angle
    of a rotation about one axis so that the study's cost and kernels take it unchanged.

    A score ``s`` becomes the quaternion ``(cos(a s / 2), sin(a s / 2), 0, 0)`` with one
    scale ``a`` for all components, ``a = (pi / 2) / max |s|`` over the training frames
    (scores beyond are clipped there). The local cost of two frames is then
    ``sum_c w_c (1 - cos(a (s_c - t_c) / 2))``: about ``(a / 2)^2 / 2`` times the squared
    Euclidean distance between the score vectors for small differences, saturating for
    large ones; with uniform weights the components weigh as their variance, as in
    Euclidean PCA space.
    """

    mean: np.ndarray  #: (3 K,) mean rotation vector of the training frames
    axes: np.ndarray  #: (C, 3 K) principal axes
    scale: float  #: a, radians per unit of score
    explained: np.ndarray  #: (C,) share of the training variance of each component

    @classmethod
    def fit(cls, recordings, components: int = 8) -> PosePCA:
        """Fit on the frames of `recordings` (the fold's training recordings)."""
        from sklearn.decomposition import PCA

        x = np.concatenate([_rotvecs(r.rotations) for r in recordings])
        if not 1 <= components <= x.shape[1]:
            raise ValueError(f"features.pca.components: must be in 1 .. {x.shape[1]} (3 x "
                             f"joints), got {components}")
        pca = PCA(n_components=components, svd_solver="full").fit(x)
        scores = pca.transform(x)
        return cls(pca.mean_, pca.components_, float(0.5 * np.pi / np.abs(scores).max()),
                   pca.explained_variance_ratio_)

    def transform(self, rotations: np.ndarray) -> np.ndarray:
        """Component quaternions (T, C, 4) of joint rotations (T, K, 4)."""
        s = (_rotvecs(rotations) - self.mean) @ self.axes.T
        half = 0.5 * np.clip(self.scale * s, -0.5 * np.pi, 0.5 * np.pi)
        out = np.zeros(s.shape + (4,))
        out[..., 0] = np.cos(half)
        out[..., 1] = np.sin(half)
        return out

    def project_frame(self, frame) -> np.ndarray:
        """`transform` of one frame (K, 4) -> (C, 4), for live use (no scipy per frame)."""
        out = np.zeros((self.axes.shape[0], 4))
        _project(np.asarray(frame, dtype=np.float64), self.mean, self.axes, self.scale,
                 np.empty(self.mean.shape[0]), out)
        return out

    def dataset(self, ds: Dataset) -> Dataset:
        """`ds` with every recording's joints replaced by the components."""
        names = tuple(PC.format(c + 1) for c in range(self.axes.shape[0]))
        recs = tuple(replace(r, rotations=self.transform(r.rotations), missing=None)
                     for r in ds)
        return replace(ds, joint_names=names, recordings=recs)


@njit(cache=True)
def _project(q, mean, axes, scale, v, out):
    _rotvec_frame(q, v)
    for c in range(axes.shape[0]):
        s = 0.0
        for i in range(v.shape[0]):
            s += axes[c, i] * (v[i] - mean[i])
        half = 0.5 * min(max(scale * s, -0.5 * np.pi), 0.5 * np.pi)
        out[c, 0] = np.cos(half)
        out[c, 1] = np.sin(half)


def _rotvecs(rotations: np.ndarray) -> np.ndarray:
    """Per frame the joints' rotation vectors side by side (T, 3 K); sign invariant."""
    q = np.asarray(rotations, dtype=np.float64)
    t, k = q.shape[:2]
    return from_wxyz(q.reshape(-1, 4)).as_rotvec().reshape(t, 3 * k)


#: representations a method may align on besides the joints themselves ("pose")
REPRESENTATIONS = ("turning", "pca")


def represent(ds: Dataset, kind: str, settings=None, train_ids=()) -> Dataset:
    """`ds` in representation `kind`: ``"turning"`` (`with_turning`, settings ``lag_s``,
    ``gain``) or ``"pca"`` (`PosePCA` fit on the recordings `train_ids`, setting
    ``components``)."""
    settings = dict(settings or {})
    if kind == "turning":
        return with_turning(ds, **settings)
    if kind == "pca":
        if not train_ids:
            raise ValueError("features.pca: needs the training recordings to fit on")
        return PosePCA.fit([ds[r] for r in train_ids], **settings).dataset(ds)
    raise ValueError(f"features: unknown representation {kind!r} (known: "
                     f"{list(REPRESENTATIONS)})")
