"""The monitor's view of the person at rest, and the frames it keeps.

`RestTracker` learns the person's rest pose (from `still_s` seconds held still between
repetitions, at any time, or from a pose held after a stalled follow; with ``rest:
start``, first from the first `calibration_s` seconds) and expresses every frame relative
to it: static differences between people and exercises leave the cost. Until a rest is
found it is a provisional one, the templates' own: a stream that starts mid-exercise or
never stands still is then compared as it comes. A joint sent as NaN or a zero-length
quaternion is held at its last good value and marked unseen for that frame.

`FrameBuffers` keep the last frames three ways: as received (held joints filled in, for
the classifier, the assessor and the rest), rest-relative (for the detector) and as the
follower compares them (rest-relative, with turning pseudo-joints where a template uses
them), so a follower can replay a repetition from its start.
"""

from __future__ import annotations

import numpy as np

from . import _kernels
from .template import CONJUGATE, rest_pose


class FrameBuffers:
    """Ring buffers of the last `n` frames (K joints): `absolute`, `relative` and
    `follower` (the same array as `relative` without turning)."""

    def __init__(self, n: int, n_joints: int, turning=None):
        self.n = n
        self.turning = turning
        self.absolute = np.zeros((n, n_joints, 4))
        self.relative = np.zeros((n, n_joints, 4))
        self.follower = np.zeros((n, 2 * n_joints, 4)) if turning is not None else self.relative

    def reset(self) -> None:
        # a new stream: nothing of the last one is compared; a frame missing before any
        # was seen is held as the identity (a valid unit 4-vector), never as zeros
        self.absolute.fill(0.0)
        self.relative[:] = (1.0, 0.0, 0.0, 0.0)
        if self.turning is not None:
            self.follower[:] = (1.0, 0.0, 0.0, 0.0)
            self.turning.reset()

    def put(self, t: int, absolute: np.ndarray, relative: np.ndarray) -> None:
        """Frame `t` as received (filled) and rest-relative; its follower frame too."""
        i = t % self.n
        self.absolute[i] = absolute
        self.relative[i] = relative
        if self.turning is not None:
            self.put_turning(t, relative)

    def put_turning(self, t: int, relative: np.ndarray) -> None:
        """Frame `t`'s follower frame (pose and turning), where the absolute and relative
        rows are written already (by `put`, or the monitor's intake kernel)."""
        self.follower[t % self.n] = self.turning.push(relative)

    def hold(self, t: int) -> None:
        """Frame `t` is missing: every buffer keeps frame t - 1's content for it, so a
        replay never sees a hole."""
        i, j = t % self.n, (t - 1) % self.n
        self.relative[i] = self.relative[j]
        if self.turning is not None:
            self.follower[i] = self.follower[j]
        self.absolute[i] = self.absolute[j]

    def recent(self, first: int, t: int) -> np.ndarray:
        """The frames first..t as received (as many as the buffer still holds)."""
        return self.absolute[np.arange(max(first, t - self.n + 1), t + 1) % self.n]


class RestTracker:
    """The person's rest pose, learnt from the stream (see the module docstring).

    Parameters
    ----------
    n_joints : int
    calibration_frames : float
        Frames at the start of the stream taken as rest.
    still_frames : int
        Frames held still (outside a repetition) that renew the rest.
    learn : bool
        Learn a rest pose at all; without (templates whose frames need no rest, e.g. an
        inertial unit's triads) every frame is compared as it comes, from the first.
    provisional : ndarray, shape (K, 4), optional
        The rest to compare with until one is found held still (the templates' own);
        None: calibrate on the first `calibration_frames` frames instead.

    Attributes
    ----------
    found : bool
        Whether the rest in use was found in the stream (False while provisional).
    """

    def __init__(self, n_joints: int, calibration_frames: float, still_frames: int,
                 learn: bool = True, provisional: np.ndarray | None = None):
        self.n_joints = n_joints
        self.learns = learn
        self.provisional = None if provisional is None else np.asarray(
            provisional, dtype=np.float64) * CONJUGATE
        self.calibration_frames = calibration_frames
        self.still_frames = max(2, int(still_frames))
        self.relative_frame = np.empty((n_joints, 4))  # the newest frame, rest-relative
        self.seen = np.ones(n_joints, dtype=np.bool_)
        self._raw = np.zeros((self.still_frames, n_joints, 4))
        self._relative = _kernels.relative_frame
        self.reset()

    def reset(self) -> None:
        self._calib = []
        # the rest pose's conjugate, (K, 4), once calibrated (or the provisional one); the
        # identity without learning
        self.rest_conj = None if self.learns else np.tile([1.0, 0.0, 0.0, 0.0],
                                                          (self.n_joints, 1))
        if self.learns and self.provisional is not None:
            self.rest_conj = self.provisional.copy()
        self.found = not self.learns
        self._unset = np.zeros(self.n_joints, dtype=bool)  # joints never measured yet
        self.any_unset = False
        self.relative_frame[:] = (1.0, 0.0, 0.0, 0.0)
        self._prev_ok = False  # whether the previous frame was one of the idle frames
        self._still = 0

    @property
    def calibrated(self) -> bool:
        return self.rest_conj is not None

    def calibrate(self, f: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Take one frame (K, 4) of the calibration: returns the measured joints (bool
        (K,)) and the frame as unit quaternions (NaN where not measured), or None if no
        joint is measured; once enough frames are in, each joint's rest is the mean of the
        frames it was measured in (a joint never measured gets its rest when first seen,
        `first_sight`)."""
        norm = np.linalg.norm(f, axis=-1, keepdims=True)
        ok = np.isfinite(norm[:, 0]) & (norm[:, 0] > 1e-6)
        if not ok.any():
            return None
        unit = np.where(ok[:, None], f / np.where(ok[:, None], norm, 1.0), np.nan)
        self._calib.append(unit)
        if len(self._calib) >= self.calibration_frames:
            frames = np.stack(self._calib)
            rest = np.tile([1.0, 0.0, 0.0, 0.0], (self.n_joints, 1))
            for k in range(self.n_joints):
                good = np.isfinite(frames[:, k, 0])
                if good.any():
                    rest[k] = rest_pose(frames[good, k][:, None])[0]
            self._unset = ~np.isfinite(frames[:, :, 0]).any(axis=0)
            self.any_unset = bool(self._unset.any())
            self.rest_conj = rest * CONJUGATE
            self.found = True
        return ok, unit

    def relate(self, f: np.ndarray) -> int:
        """`relative_frame` := rest^-1 * f per joint; joints not measured keep their last
        value and are marked in `seen`. Returns how many joints were not measured."""
        return self._relative(self.rest_conj, f, self.relative_frame, self.seen)

    def first_sight(self, f: np.ndarray) -> None:
        """A joint measured for the first time: its rest is that pose."""
        for k in np.flatnonzero(self._unset & self.seen):
            q = f[k] / np.linalg.norm(f[k])
            self.rest_conj[k] = q * CONJUGATE
            self.relative_frame[k] = (1.0, 0.0, 0.0, 0.0)
            self._unset[k] = False
        self.any_unset = bool(self._unset.any())

    def learn(self, f: np.ndarray, calm: bool) -> bool:
        """An idle frame as received: count frames held still; each `still_frames` of them
        renews the rest pose. Returns whether the first rest of the stream was found now
        (the provisional one replaced)."""
        if not self.learns:
            return False
        fast = not (self._prev_ok and calm)
        self._prev_ok = True
        self._still = 0 if fast else self._still + 1
        self._raw[self._still % self.still_frames] = f
        if self._still and self._still % self.still_frames == 0:
            first = not self.found
            self.rest_from(self._raw)
            return first
        return False

    def interrupt(self) -> None:
        """A repetition was followed: the count of still frames starts again."""
        self._prev_ok = False
        self._still = 0

    def rest_from(self, frames: np.ndarray) -> None:
        """The mean pose of frames (T, K, 4) held still (as received) is the new rest."""
        if not self.learns:
            return
        norm = np.linalg.norm(frames, axis=-1, keepdims=True)
        good = (norm[..., 0] > 1e-6).all(axis=0)  # a joint never seen yet keeps its rest
        if not good.any():
            return
        rest = rest_pose(frames[:, good] / norm[:, good])
        self.rest_conj[good] = rest * CONJUGATE
        self.found = True
