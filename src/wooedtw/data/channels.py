"""A recording's channels: rotations and vectors, each aligned by the same kernels.

Every kernel of `wooedtw.dtw` compares unit 4-vectors per channel with the local cost
``w (1 - |a . b|)``. A **rotation** channel is a unit quaternion, and that cost is the
rotation distance. A **vector** channel (an accelerometer's, gyroscope's or
magnetometer's triad, a position) of scale `s` is lifted to the unit 4-vector

    lift(x) = (1, x / s) / |(1, x / s)|           (|x / s| clipped to 1)

and its local cost is then ``1 - cos`` of the angle between the two lifted vectors: 0 for
equal vectors, about ``|x - y|^2 / (2 s^2)`` for small ones, rising with their distance,
at most 1 (for ``x = -y`` of length `s`). The clip keeps ``1 + x . y / s^2 >= 0``, so the
absolute value in the kernels' cost never folds opposite vectors onto each other; choose
`s` about the largest magnitude the channel reaches (2 g for an accelerometer).

So a recording of rotations and vectors is one array of unit 4-vectors (T, C, 4) that
`align`, `OnlineAligner`, `BatchEvaluator`, `Spring`, CMA-ES and the monitor take
unchanged, with one weight per channel; `Channel` says what each column is, and `unlift`
gives the vectors back.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: a rotation (unit quaternion); a vector (lifted); an angular rate, a vector in rad/s
#: (a gyroscope's), whose own magnitude says how fast its segment turns
KINDS = ("rotation", "vector", "rate")


@dataclass(frozen=True)
class Channel:
    """One column of a recording's channel array.

    Attributes
    ----------
    name : str
        E.g. ``"Left femur"`` (a rotation) or ``"u2 acc"`` (a vector).
    kind : {'rotation', 'vector', 'rate'}
        A rate is a vector of angular velocity (rad/s), lifted like any vector; the
        monitor reads how still a person is from its magnitude.
    scale : float
        A vector channel's scale `s` (see the module docstring); 1 for a rotation.
    unit : str
        A vector channel's unit (``"m/s^2"``, ``"rad/s"``, ...); "" for a rotation.
    """

    name: str
    kind: str = "rotation"
    scale: float = 1.0
    unit: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"channel {self.name!r}: kind must be one of {KINDS}, got "
                             f"{self.kind!r}")
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"channel {self.name!r}: scale must be a positive number, got "
                             f"{self.scale!r}")

    def as_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "scale": self.scale, "unit": self.unit}

    @classmethod
    def from_dict(cls, d: dict, where: str = "channel") -> Channel:
        try:
            return cls(str(d["name"]), str(d.get("kind", "rotation")),
                       float(d.get("scale", 1.0)), str(d.get("unit", "")))
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{where}: missing or bad {exc}") from None


def channels_differ(given: Sequence[Channel], wanted: Sequence[Channel]) -> str | None:
    """How a recording's channels are not a templates file's.

    A recording read with other options (``dims=3`` for 2-D templates) is no input for
    them, though its channels have the same names.

    Parameters
    ----------
    given : sequence of Channel
        The recording's channels.
    wanted : sequence of Channel
        The templates' channels.

    Returns
    -------
    str or None
        The first difference in count, name, kind, unit or scale (``"channel nose is
        frame xyz, the templates' frame xy"``), or None where they are the same.
    """
    if len(given) != len(wanted):
        return f"{len(given)} channels, the templates' {len(wanted)}"
    for g, w in zip(given, wanted, strict=True):
        if g.name != w.name:
            return f"channel {g.name!r} where the templates have {w.name!r}"
        for what in ("kind", "unit", "scale"):
            a, b = getattr(g, what), getattr(w, what)
            if a != b and not (what == "scale" and np.isclose(a, b)):
                return f"channel {g.name} is {a or 'none'}, the templates' {b or 'none'}"
    return None


def rotation_channels(names: Sequence[str]) -> tuple[Channel, ...]:
    return tuple(Channel(n) for n in names)


def motion_arrays(channels: Sequence[Channel]) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, its kind code (0 rotation, 1 vector, 2 rate) and scale, for the
    monitor's stillness kernel."""
    return (np.array([KINDS.index(c.kind) for c in channels], dtype=np.int64),
            np.array([c.scale for c in channels], dtype=np.float64))


def lift(x: np.ndarray, scale) -> np.ndarray:
    """Vectors (..., 3) as unit 4-vectors (..., 4) for the kernels, `scale` a number or one
    per vector of the last but one axis; NaN stays NaN (a missing sample)."""
    x = np.asarray(x, dtype=np.float64)
    s = np.asarray(scale, dtype=np.float64)
    u = x / (s[..., None] if s.ndim else s)
    norm = np.linalg.norm(u, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(norm > 1.0, u / norm, u)
    out = np.concatenate([np.ones(u.shape[:-1] + (1,)), u], axis=-1)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def unlift(u: np.ndarray, scale) -> np.ndarray:
    """`lift` undone (for vectors that were not clipped)."""
    u = np.asarray(u, dtype=np.float64)
    s = np.asarray(scale, dtype=np.float64)
    w = u[..., :1]
    return u[..., 1:] / w * (s[..., None] if s.ndim else s)


def vector_cost(x: np.ndarray, y: np.ndarray, scale: float) -> np.ndarray:
    """The local cost of two vectors (..., 3) of one channel: ``1 - |lift(x) . lift(y)|``."""
    return 1.0 - np.abs(np.einsum("...c,...c->...", lift(x, scale), lift(y, scale)))
