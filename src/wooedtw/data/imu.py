"""Wearable inertial units in: readers, and the channels a unit gives the aligner.

A recording of U units is a raw array (T, U, 9): per unit the accelerometer (m/s^2),
gyroscope (rad/s) and magnetometer (any unit) triads, in the unit's own frame, NaN where a
sample or a triad is missing (a unit without magnetometer has NaN there throughout).

`ImuRepresentation` turns it into the aligner's channels (`wooedtw.data.channels`), in one
of these ways per unit, by configuration:

- ``acc``, ``gyr``, ``mag``: the triads themselves as vector channels (optionally low-pass
  filtered, causally), each with its scale. They are in the unit's frame, so they do not
  depend on which way the person faces, and need no rest pose: a stream can start
  mid-exercise;
- ``orientation``: each unit's orientation from a sensor-fusion filter of the `ahrs`
  package (Madgwick, Mahony or an EKF; the magnetometer where present), expressed
  relative to a reference unit's (so the person's heading cancels) - a rotation channel,
  as a skeleton's joints are.

`ImuStream` does the same one sample at a time (the filters run online), for a live
monitor; `ImuRepresentation.frames` runs it over a whole recording, so offline and online
channels are the same numbers.

The readers are in `wooedtw.data.readers`: ``physio-imu`` (the Physical Therapy
Exercises Dataset's layout) and ``imu-table`` (a CSV or Parquet table: a time column and
``<unit>_<triad>_<axis>`` columns).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..settings import Settings
from .channels import Channel, lift

TRIADS = ("acc", "gyr", "mag")
AXES = ("x", "y", "z")
FILTERS = ("madgwick", "mahony", "ekf")


@dataclass(frozen=True)
class ImuRecording:
    """Raw samples of several units at one rate.

    Attributes
    ----------
    samples : ndarray, shape (T, U, 9)
        acc, gyr, mag (x, y, z each) per unit; NaN where missing.
    units : tuple of str
    frame_rate : float
    source : str
    times : ndarray, shape (T,), optional
        Each sample's time stamp in seconds, where the file has them (they may jitter).
    """

    samples: np.ndarray
    units: tuple[str, ...]
    frame_rate: float
    source: str = ""
    times: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def n_frames(self) -> int:
        return int(self.samples.shape[0])

    def slice(self, first: int, last: int) -> ImuRecording:
        return ImuRecording(self.samples[first:last + 1], self.units, self.frame_rate,
                            f"{self.source}[{first}:{last + 1}]")


@dataclass(frozen=True)
class ImuRepresentation(Settings):
    """How inertial units become the aligner's channels (config key ``representation`` of
    an ``imu`` source; see the module docstring).

    Attributes
    ----------
    channels : tuple of str
        Per unit, in this order, any of ``orientation``, ``acc``, ``gyr``, ``mag``.
    filter : str
        The orientation filter: ``madgwick``, ``mahony`` or ``ekf`` (the `ahrs` package).
    reference_unit : str
        The unit whose orientation the others' are expressed in ("" the first unit); its own
        orientation channel is left out.
    lowpass_hz : float
        Cut-off of a causal first-order low-pass on the triads (0: none).
    acc_scale, gyr_scale, mag_scale : float
        Scales of the vector channels: about the largest magnitude each reaches.
    """

    section = "representation"
    channels: tuple[str, ...] = ("acc", "gyr")
    filter: str = "madgwick"
    reference_unit: str = ""
    lowpass_hz: float = 0.0
    acc_scale: float = 19.62
    gyr_scale: float = 5.0
    mag_scale: float = 1.5

    def check(self) -> None:
        if not self.channels or set(self.channels) - {"orientation", *TRIADS}:
            raise ValueError(f"channels: any of orientation, acc, gyr, mag, got "
                             f"{list(self.channels)}")
        if len(set(self.channels)) != len(self.channels):
            raise ValueError(f"channels: each once, got {list(self.channels)}")
        if self.filter not in FILTERS:
            raise ValueError(f"filter: one of {FILTERS}, got {self.filter!r}")
        if not 0 <= self.lowpass_hz <= 1000:
            raise ValueError(f"lowpass_hz: must be in [0, 1000], got {self.lowpass_hz}")
        for name in ("acc_scale", "gyr_scale", "mag_scale"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")

    def scale(self, triad: str) -> float:
        return {"acc": self.acc_scale, "gyr": self.gyr_scale, "mag": self.mag_scale}[triad]

    def reference(self, units: Sequence[str]) -> str:
        ref = self.reference_unit or units[0]
        if ref not in units:
            raise ValueError(f"representation.reference_unit: {ref!r} is not a unit "
                             f"({list(units)})")
        return ref

    def channel_list(self, units: Sequence[str]) -> tuple[Channel, ...]:
        """The channels, in order: per unit, its `channels` (the reference unit without
        its orientation)."""
        ref = self.reference(units) if "orientation" in self.channels else None
        out = []
        for u in units:
            for c in self.channels:
                if c == "orientation":
                    if u != ref:
                        out.append(Channel(f"{u} orientation"))
                else:
                    out.append(Channel(f"{u} {c}", "rate" if c == "gyr" else "vector",
                                       self.scale(c),
                                       {"acc": "m/s^2", "gyr": "rad/s", "mag": ""}[c]))
        return tuple(out)

    def stream(self, units: Sequence[str], frame_rate: float) -> ImuStream:
        return ImuStream(self, tuple(units), float(frame_rate))

    def frames(self, rec: ImuRecording) -> np.ndarray:
        """The channels of a whole recording (T, C, 4), as `stream` gives them."""
        return self.stream(rec.units, rec.frame_rate).frames(rec.samples)


class OrientationFilter:
    """One unit's orientation (w, x, y, z), one sample at a time, by a filter of the `ahrs`
    package: ``madgwick``, ``mahony`` or ``ekf``; the magnetometer is used where given
    (and `use_mag`). It starts from the accelerometer's (and compass') pose; a sample
    without a finite accelerometer and gyroscope keeps the last orientation."""

    def __init__(self, frame_rate: float, kind: str = "madgwick", use_mag: bool = True):
        from ahrs import filters  # a dependency of the orientation channels only

        if kind not in FILTERS:
            raise ValueError(f"filter: one of {FILTERS}, got {kind!r}")
        self.kind = kind
        self.use_mag = use_mag
        self._f = {"madgwick": filters.Madgwick, "mahony": filters.Mahony,
                   "ekf": filters.EKF}[kind](frequency=frame_rate)
        self.reset()

    def reset(self) -> None:
        self.q = np.array([1.0, 0.0, 0.0, 0.0])
        self._started = False

    def push(self, acc, gyr, mag=None) -> np.ndarray:
        acc = np.asarray(acc, dtype=np.float64)
        gyr = np.asarray(gyr, dtype=np.float64)
        if not (np.isfinite(acc).all() and np.isfinite(gyr).all()) or not np.linalg.norm(acc):
            return self.q
        with_mag = (self.use_mag and mag is not None and np.isfinite(mag).all()
                    and np.linalg.norm(mag) > 0)
        if not self._started:
            from ahrs.common.orientation import acc2q, ecompass

            q0 = ecompass(acc, mag, representation="quaternion") if with_mag else acc2q(acc)
            self.q = np.asarray(q0, dtype=np.float64) / np.linalg.norm(q0)
            self._started = True
            return self.q
        f = self._f
        if with_mag:
            q = (f.update(self.q, gyr, acc, mag) if self.kind == "ekf"
                 else f.updateMARG(self.q, gyr, acc, mag))
        else:
            q = f.update(self.q, gyr, acc) if self.kind == "ekf" else f.updateIMU(self.q, gyr,
                                                                                 acc)
        q = np.asarray(q, dtype=np.float64)
        n = np.linalg.norm(q)
        if np.isfinite(n) and n > 0:
            self.q = q / n
        return self.q

    def run(self, samples: np.ndarray) -> np.ndarray:
        """The orientations (T, 4) of one unit's samples (T, 9), from a fresh start."""
        self.reset()
        return np.stack([self.push(x[0:3], x[3:6], x[6:9]).copy() for x in samples])


class ImuStream:
    """`ImuRepresentation` one sample (U, 9) at a time: the low-pass and the orientation
    filters keep their state between calls. A missing triad (NaN) gives a NaN channel (the
    monitor holds it and leaves it out of the cost); the filters skip it."""

    def __init__(self, rep: ImuRepresentation, units: tuple[str, ...], frame_rate: float):
        self.rep = rep
        self.units = units
        self.frame_rate = frame_rate
        self.channels = rep.channel_list(units)
        self._alpha = (1.0 - np.exp(-2 * np.pi * rep.lowpass_hz / frame_rate)
                       if rep.lowpass_hz > 0 else 1.0)
        self._orient = "orientation" in rep.channels
        self._ref = units.index(rep.reference(units)) if self._orient else -1
        self._triads = [c for c in rep.channels if c != "orientation"]
        offset = {"acc": 0, "gyr": 3, "mag": 6}
        self._cols = [offset[c] + i for c in self._triads for i in range(3)]
        self._scales = np.array([rep.scale(c) for c in self._triads])
        if self._orient:
            self._filters = [OrientationFilter(frame_rate, rep.filter) for _ in units]
        self.reset()

    def reset(self) -> None:
        self._smooth = None
        if self._orient:
            for f in self._filters:
                f.reset()

    def push(self, sample) -> np.ndarray:
        """One sample (U, 9) -> the channels (C, 4)."""
        x = np.asarray(sample, dtype=np.float64).reshape(len(self.units), 9)
        self.push_smooth(x)  # a missing value stays missing; the next good one restarts
        return self._channels(x, self._smooth)

    def _channels(self, x: np.ndarray, smooth: np.ndarray) -> np.ndarray:
        """The channels (C, 4) of one raw sample `x` (U, 9) and its low-passed `smooth`."""
        vec = lift(smooth[:, self._cols].reshape(len(self.units), -1, 3), self._scales)
        if not self._orient:
            return vec.reshape(-1, 4)
        q = [f.push(x[k, 0:3], x[k, 3:6], x[k, 6:9]) for k, f in enumerate(self._filters)]
        conj_ref = q[self._ref] * np.array([1.0, -1.0, -1.0, -1.0])
        out, v = [], 0
        for k in range(len(self.units)):
            for c in self.rep.channels:
                if c == "orientation":
                    if k != self._ref:
                        out.append(_product(conj_ref, q[k]))
                else:
                    out.append(vec[k, v % len(self._triads)])
                    v += 1
        return np.stack(out)

    def frames(self, samples: np.ndarray) -> np.ndarray:
        """The channels of many samples (T, U, 9) at once, from this stream's state on:
        the same numbers as `push` one by one (the low-pass runs over time; the vector
        channels are lifted together)."""
        x = np.asarray(samples, dtype=np.float64)
        if self._orient:
            return np.stack([self.push(s) for s in x]) if len(x) else np.empty(
                (0, len(self.channels), 4))
        smooth = np.empty_like(x)
        for i in range(len(x)):  # the recursion of `push`, all channels at once
            self.push_smooth(x[i])
            smooth[i] = self._smooth
        vec = lift(smooth[:, :, self._cols].reshape(len(x), len(self.units), -1, 3),
                   self._scales)
        return vec.reshape(len(x), -1, 4)

    def push_smooth(self, x: np.ndarray) -> None:
        if self._smooth is None or self._alpha >= 1.0:
            self._smooth = x.copy()
            return
        fresh = np.isfinite(x) & ~np.isfinite(self._smooth)
        self._smooth = np.where(fresh, x, self._smooth)
        self._smooth = np.where(np.isfinite(x), self._smooth + self._alpha
                                * (x - self._smooth), np.nan)


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
