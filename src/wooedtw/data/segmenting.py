"""Segment truth from a chosen signal: which signal of a recording, how it moves, the event
rule that cuts it into five segments, and the refusal when it does not move.

A **segment signal** is one number per frame taken from the recording's marker positions
or joint angles, never from the rotations the alignment uses, so the labels stay an
independent ground truth:

- ``markers``: the mean position of one or more markers along an axis (``z`` is vertical
  in UI-PRMD's Vicon files), in millimetres; e.g. the pelvis height, a toe's height;
- ``distance``: the distance between two markers, in millimetres;
- ``angle``: one Euler component of a segment of the angle files, in degrees (unwrapped).

The **event rule** (`PhaseRule`) reads the signal's excursion from its resting value
at the start: leave the rest (`leave` of the way to the extreme), reach the extreme
(`bottom`), hold, return, back at rest; for a signal that drops (pelvis in a squat) or one
that rises (a toe in a leg raise). ``side: either`` takes, per recording, whichever of the
named signal and its left/right mirror moves more, for movements done with either limb.

The **refusal**: a recording whose signal moves less than `min_range` (default 30 mm or
10 degrees), that is already moving at its first frame or has not come back from the
extreme by its last, raises `SegmentationError`; no labels are made from noise.

The pelvis rule of the first UI-PRMD studies is the preset ``pelvis`` (the default).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from .mirroring import partner, spellings
from .recording import Recording, segments_from_starts

#: The 39 markers of UI-PRMD's Vicon position files, in column order (Plug-in Gait
#: full-body marker set; see the data README for the evidence).
PLUGIN_GAIT_MARKERS: tuple[str, ...] = (
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LUPA",
    "LELB", "LFRM", "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB",
    "RFIN", "LASI", "RASI", "LPSI", "RPSI", "LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE",
    "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE",
)
#: Default `min_range` per unit: below it a recording's signal counts as noise.
DEFAULT_MIN_RANGE = {"mm": 30.0, "deg": 10.0}
_AXES = {"x": 0, "y": 1, "z": 2}
_COMPONENTS = {"Y": 0, "X": 1, "Z": 2}  # UI-PRMD angle triples are (Y, X, Z)


@dataclass(frozen=True)
class PhaseRule:
    """The event rule on a signal's excursion from rest.

    With ``e = (rest - s) / (rest - extreme)`` for a dropping signal s (``(s - rest) /
    (extreme - rest)`` for a rising one; 0 at rest, 1 at the extreme; rest = median over the
    first `baseline_s` seconds): the first segment lasts until e first reaches `leave`; the
    second until e first reaches `bottom`; the third until e last exceeds `bottom`; the
    fourth until e last exceeds `leave`; the fifth after.
    """

    leave: float = 0.1
    bottom: float = 0.9
    baseline_s: float = 0.3
    smooth_frames: int = 5

    def check(self) -> None:
        if not 0 < self.leave < self.bottom < 1:
            raise ValueError(f"phase_rule: need 0 < leave < bottom < 1, got leave="
                             f"{self.leave}, bottom={self.bottom}")


class SegmentationError(ValueError):
    """A recording whose signal gives no segments: `reason` says why, `excursion` is how
    far the signal moved from rest in the rule's direction (signal units; NaN if unknown)."""

    def __init__(self, where: str, reason: str, excursion: float = float("nan")):
        super().__init__(f"{where}: {reason}")
        self.where = where
        self.reason = reason
        self.excursion = excursion


_MARKER = re.compile(r"^[LR][A-Z0-9]")  # LTOE, LKneeAngles (not Root, LowerBack)
_SIDES = (("Left ", "Right "), ("Right ", "Left "), ("l_", "r_"), ("r_", "l_"))


def mirror_name(name: str) -> str | None:
    """The other side's name of an angle segment or joint (Left <-> Right, l_ <-> r_) or of
    a marker (LTOE <-> RTOE); None for a name without a side (C7, Thorax)."""
    for a, b in _SIDES:
        if name.startswith(a):
            return b + name[len(a):]
    if _MARKER.match(name):
        return {"L": "R", "R": "L"}[name[0]] + name[1:]
    return None


@dataclass(frozen=True)
class SegmentSignal:
    """Which signal of a recording gives its segments (every field is a config key).

    Exactly one of `markers`, `distance` or `angle` names the signal.

    Attributes
    ----------
    markers : tuple of str
        Plug-in Gait marker names; the signal is their mean position along `axis`.
    axis : {'x', 'y', 'z'}
        Axis of `markers` (z is vertical in UI-PRMD's Vicon files).
    distance : tuple of two str
        Two marker names; the signal is the distance between them.
    angle : str
        A segment of the angle files (e.g. 'Right shoulder'); with `component`, which of its
        (Y, X, Z) Euler angles.
    component : {'Y', 'X', 'Z'}
    direction : {'drop', 'rise', 'auto'}
        How the signal leaves rest; 'auto' takes, for the whole data set, the direction in
        which the median recording moves further.
    side : {'fixed', 'either'}
        'either': per recording, whichever of the named signal and its left/right mirror
        moves further in `direction`.
    min_range : float or None
        Smallest excursion from rest that is movement, in the signal's units; None takes
        `DEFAULT_MIN_RANGE` (30 mm, 10 degrees).
    """

    markers: tuple[str, ...] = ()
    axis: str = "z"
    distance: tuple[str, ...] = ()
    angle: str = ""
    component: str = "Y"
    direction: str = "auto"
    side: str = "fixed"
    min_range: float | None = None

    @classmethod
    def preset(cls, name: str) -> SegmentSignal:
        """A named signal: 'pelvis' (mean height of LASI, RASI, LPSI, RPSI, dropping),
        'spine base' (the Kinect's spine-base height, dropping) or 'root height' (an
        Acclaim skeleton's root, dropping)."""
        presets = {"pelvis": cls(markers=("LASI", "RASI", "LPSI", "RPSI"), axis="z",
                                 direction="drop"),
                   # the Kinect's joint 0 (absolute; y is up in its position files)
                   "spine base": cls(markers=("Spine base",), axis="y", direction="drop"),
                   # an Acclaim skeleton's root (ASF/AMC: y is up)
                   "root height": cls(markers=("root",), axis="y", direction="drop")}
        if name not in presets:
            raise ValueError(f"signal.preset: unknown preset {name!r} (known: "
                             f"{', '.join(presets)})")
        return presets[name]

    @classmethod
    def from_dict(cls, d: Mapping | None, default: str = "pelvis") -> SegmentSignal:
        """From a config mapping; empty or missing means the `default` preset (a format's
        own, `Reader.default_signal`), and a 'preset' key starts from that preset with
        the other keys overriding it."""
        d = dict(d or {})
        known = {f.name for f in fields(cls)} | {"preset"}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"signal: unknown keys {unknown} (known: {sorted(known)})")
        if "preset" in d:
            base = cls.preset(d.pop("preset"))
        else:
            base = cls.preset(default) if not d else cls()
        for key in ("markers", "distance"):
            if isinstance(d.get(key), str):
                d[key] = (d[key],)
            if key in d:
                d[key] = tuple(d[key])
        sig = replace(base, **d)
        sig.check()
        return sig

    def as_dict(self) -> dict:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in fields(self)}

    @property
    def kind(self) -> str:
        return "markers" if self.markers else "distance" if self.distance else "angle"

    @property
    def unit(self) -> str:
        return "deg" if self.kind == "angle" else "mm"

    @property
    def smallest_range(self) -> float:
        return DEFAULT_MIN_RANGE[self.unit] if self.min_range is None else self.min_range

    def describe(self) -> str:
        """A short name for messages and figures, e.g. 'RANK z'."""
        if self.kind == "markers":
            names = self.markers[0] if len(self.markers) == 1 else \
                f"mean of {', '.join(self.markers)}"
            return f"{names} {self.axis}"
        if self.kind == "distance":
            return f"distance {self.distance[0]}-{self.distance[1]}"
        return f"{self.angle} {self.component} angle"

    def check(self) -> None:
        given = [k for k in ("markers", "distance", "angle") if getattr(self, k)]
        if len(given) != 1:
            raise ValueError(f"signal: name exactly one of markers, distance or angle, got "
                             f"{given or 'none'}")
        if self.distance and len(self.distance) != 2:
            raise ValueError(f"signal.distance: needs two markers, got {list(self.distance)}")
        if self.axis not in _AXES:
            raise ValueError(f"signal.axis: {self.axis!r} is not one of x, y, z")
        if self.component not in _COMPONENTS:
            raise ValueError(f"signal.component: {self.component!r} is not one of Y, X, Z")
        if self.direction not in ("drop", "rise", "auto"):
            raise ValueError(f"signal.direction: {self.direction!r} is not drop, rise or auto")
        if self.side not in ("fixed", "either"):
            raise ValueError(f"signal.side: {self.side!r} is not fixed or either")
        if self.side == "either" and self.mirrored() == self and not any(
                spellings(n) for n in self.markers + self.distance + (self.angle,) if n):
            raise ValueError(f"signal.side: 'either' needs a left or right {self.kind}, "
                             f"{self.describe()} has no mirror")
        if self.min_range is not None and not self.min_range >= 0:
            raise ValueError(f"signal.min_range: must be >= 0, got {self.min_range}")

    def check_names(self, marker_names, angle_names) -> None:
        """Raise ValueError unless every marker or angle named (and, with side 'either',
        its mirror) is in the reader's tables."""
        names = tuple(marker_names) + tuple(angle_names)
        if self.side == "either" and self.mirrored(names) == self:
            raise ValueError(f"signal.side: 'either' needs a left or right {self.kind}, "
                             f"{self.describe()} has no mirror among the names")
        sigs = [self, self.mirrored(names)] if self.side == "either" else [self]
        for sig in sigs:
            for name in sig.markers + sig.distance:
                if name not in marker_names:
                    raise ValueError(f"signal: unknown marker {name!r} (markers: "
                                     f"{', '.join(marker_names)})")
            if sig.angle and sig.angle not in angle_names:
                raise ValueError(f"signal.angle: unknown segment {sig.angle!r} (segments: "
                                 f"{', '.join(angle_names)})")

    def mirrored(self, names: Sequence[str] = ()) -> SegmentSignal:
        """The same signal on the other side of the body (names without a side stay);
        with the reader's `names`, any spelling `wooedtw.data.mirroring.partner` pairs
        (the Acclaim 'rtibia' / 'ltibia')."""
        def other(n):
            return (partner(n, names) if names else None) or mirror_name(n) or n

        return replace(self, markers=tuple(map(other, self.markers)),
                       distance=tuple(map(other, self.distance)),
                       angle=other(self.angle) if self.angle else "")

    def extract(self, angles: np.ndarray, positions: np.ndarray,
                angle_names=None, marker_names=PLUGIN_GAIT_MARKERS) -> np.ndarray:
        """The signal of one recording, NaN where its markers or angles are missing.

        Parameters
        ----------
        angles : ndarray, shape (T, S, 3)
            The angle file's triples (degrees), named by `angle_names`.
        positions : ndarray, shape (T, P, 3)
            The position file's markers (mm), named by `marker_names`; an all-zero marker
            is missing.
        """
        if self.kind == "angle":
            k = list(angle_names).index(self.angle)
            x = angles[:, k, _COMPONENTS[self.component]].astype(np.float64)
            ok = np.abs(angles[:, k]).sum(axis=1) > 0  # a zero-filled triple is missing
            out = np.full(len(x), np.nan)
            if ok.any():  # unwrap Euler wrap-arounds over the frames that are there
                out[ok] = np.unwrap(x[ok], period=360.0)
            return out
        names = self.markers or self.distance
        idx = [list(marker_names).index(n) for n in names]
        p = positions[:, idx].astype(np.float64)
        if self.kind == "markers":
            v = p[:, :, _AXES[self.axis]]
            v[v == 0] = np.nan  # zero-filled markers are missing
            with np.errstate(all="ignore"):
                return np.nanmean(v, axis=1)
        missing = (p == 0).all(axis=2).any(axis=1)
        d = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
        d[missing] = np.nan
        return d


def _smoothed(signal: np.ndarray, rule: PhaseRule) -> np.ndarray | None:
    h = pd.Series(signal).interpolate(limit_direction="both").to_numpy()
    if not np.isfinite(h).all():
        return None
    if rule.smooth_frames > 1:
        h = pd.Series(h).rolling(rule.smooth_frames, center=True,
                                 min_periods=1).mean().to_numpy()
    return h


def _rest(h: np.ndarray, frame_rate: float, rule: PhaseRule) -> float:
    """The rest value: median of the first `baseline_s` seconds (at least one frame)."""
    return float(np.median(h[:max(1, int(round(rule.baseline_s * frame_rate)))]))


def excursion(signal: np.ndarray, frame_rate: float, rule: PhaseRule,
              direction: str) -> float:
    """How far `signal` moves from its rest at the start in `direction` ('drop' or 'rise'),
    after the rule's gap filling and smoothing; NaN if it has no usable frame."""
    h = _smoothed(-signal if direction == "rise" else signal, rule)
    if h is None:
        return float("nan")
    return _rest(h, frame_rate, rule) - float(h.min())


def phases_from_signal(signal: np.ndarray, frame_rate: float, rule: PhaseRule,
                       where: str, direction: str = "drop", min_range: float = 0.0,
                       unit: str = "mm") -> np.ndarray:
    """Five segment indices per frame from a signal (NaN = missing frame).

    Raises
    ------
    SegmentationError
        If the signal has no usable frame, moves less than `min_range` from rest in
        `direction`, is already `leave` of the way at its first frame, or is still beyond
        `bottom` at its last.
    """
    rule.check()
    if direction not in ("drop", "rise"):
        raise ValueError(f"direction: {direction!r} is not drop or rise")
    # a rising signal is a dropping one upside down: one code path, the same arithmetic
    h = _smoothed(-signal if direction == "rise" else signal, rule)
    if h is None:
        raise SegmentationError(where, "no usable frame of the segment signal")
    standing = _rest(h, frame_rate, rule)
    low = float(h.min())
    moved = standing - low
    verb = "rises" if direction == "rise" else "drops"
    if moved <= 0 or moved < min_range:
        # started inside the movement (e.g. at a squat's bottom): it ends far the other
        # way from where it started, where a signal that moves the wrong way comes back
        n0 = max(1, int(round(rule.baseline_s * frame_rate)))
        back = float(np.median(h[-n0:])) - standing
        if back >= max(min_range, 2 * max(moved, 0.0)) and back > 0:
            raise SegmentationError(
                where, f"already moving at its first frame: it ends {back:.1f} {unit} the "
                       f"other way from its first {rule.baseline_s:g} s and {verb} only "
                       f"{max(moved, 0.0):.1f} {unit} (starts mid-movement, no rest before "
                       "it)", max(moved, 0.0))
        raise SegmentationError(
            where, f"{verb} only {max(moved, 0.0):.1f} {unit} from rest (min_range "
                   f"{min_range:g} {unit})", max(moved, 0.0))
    drop = (standing - h) / moved
    if drop[0] >= rule.leave:
        raise SegmentationError(where, f"already {drop[0]:.0%} of the way at its first "
                                       "frame (no rest before the movement)", moved)
    if drop[-1] >= rule.bottom:
        raise SegmentationError(where, f"still {drop[-1]:.0%} of the way at its last "
                                       "frame (no return)", moved)
    above_leave = np.flatnonzero(drop >= rule.leave)
    above_bottom = np.flatnonzero(drop >= rule.bottom)
    starts = [0, above_leave[0], above_bottom[0], above_bottom[-1] + 1, above_leave[-1] + 1]
    n = len(h)
    # degenerate timings (e.g. no wrap-up): keep every segment at least one frame long
    for k in range(1, 5):
        starts[k] = min(max(starts[k], starts[k - 1] + 1), n - 5 + k)
    return segments_from_starts(starts, n, where)


def choose_direction(signals: list[np.ndarray], frame_rate: float,
                     rule: PhaseRule) -> str:
    """'drop' or 'rise': the direction in which the median recording moves further."""
    drops = [excursion(s, frame_rate, rule, "drop") for s in signals]
    rises = [excursion(s, frame_rate, rule, "rise") for s in signals]
    return "rise" if np.nanmedian(rises) > np.nanmedian(drops) else "drop"


def checked_rule(rule: PhaseRule | None, signal: SegmentSignal,
                 segment_names: Sequence[str]) -> PhaseRule:
    """The phase rule (default `PhaseRule()`) once it, the signal and the five segment
    names are checked (ValueError naming the setting): what a reader of recordings with
    a segment signal checks before it reads a file."""
    rule = rule or PhaseRule()
    rule.check()
    signal.check()
    if len(segment_names) != 5:
        raise ValueError("segment_names: the segment rule labels exactly 5 segments")
    return rule


def segment_read(read, sig: SegmentSignal, sides, frame_rate: float, rule: PhaseRule,
                 min_share: float, action: str, report=None):
    """Recordings with segments from their signal, for the readers of marker and angle
    files (UI-PRMD, C3D): `read` holds per recording (id, subject, angle file, position
    file, rotations, [signal per side], held mask, correct). Side 'either' takes the side
    that moves further; direction 'auto' one direction for the whole data set. Returns
    (recordings, excluded, direction); too many refusals raise (`min_share`)."""
    direction = sig.direction
    if direction == "auto":  # one direction for the whole data set, never per recording
        direction = choose_direction([_livelier(r[5], frame_rate, rule) for r in read],
                                     frame_rate, rule)
        if report is not None:
            report(f"{action}: segment signal {sig.describe()}: direction auto chose "
                   f"{direction}s")
    recs, refused = [], []
    for rid, subject, path, pos_path, q, signals, held, correct in read:
        k = 0
        if len(signals) == 2:  # side 'either': the side that moves further
            moved = [np.nan_to_num(excursion(x, frame_rate, rule, direction), nan=-np.inf)
                     for x in signals]
            k = int(moved[1] > moved[0])
        source = pos_path if sides[k].kind != "angle" else path
        try:
            seg = phases_from_signal(signals[k], frame_rate, rule, str(source), direction,
                                     sig.smallest_range, sig.unit)
        except SegmentationError as exc:
            refused.append((rid, exc))
            continue
        recs.append(Recording(rid, q, seg, subject, frame_rate, Path(path).name,
                              signal=signals[k],
                              signal_label=f"{sides[k].describe()} ({sig.unit})",
                              correct=correct, missing=held if held.any() else None))
    excluded = _refusals(action, sig, direction, refused, len(read), min_share, report)
    return recs, excluded, direction


def _livelier(signals, frame_rate: float, rule: PhaseRule):
    """Of a recording's signals (one per side), the one that moves more either way."""
    def moved(x):
        return np.nan_to_num(excursion(x, frame_rate, rule, "rise")
                             + excursion(x, frame_rate, rule, "drop"), nan=-np.inf)

    return max(signals, key=moved)


def _refusals(action, sig, direction, refused, total, min_share, report):
    """Stop, in one line, if more recordings were refused than `min_share` allows; else
    report each one left out and return them as (recording, reason) pairs."""
    if not refused:
        return ()
    share = len(refused) / total
    if 1 - share < min_share - 1e-12:
        rid, exc = refused[0]
        moved = [e.excursion for _, e in refused if np.isfinite(e.excursion)]
        found = (f"; the refused ones move {min(moved):.1f}-{max(moved):.1f} {sig.unit}"
                 if moved else "")
        raise ValueError(
            f"{action}: {len(refused)} of {total} recordings ({share:.0%}) cannot be segmented "
            f"by {sig.describe()} ({direction}), e.g. {rid}: {exc.reason}{found}; choose a "
            f"signal that moves (docs/adding-a-motor-action.md) or allow leaving a few out "
            f"with min_share (now {min_share:g})")
    for rid, exc in refused:
        if report is not None:
            report(f"{action}: left out {rid}: {exc.reason}")
    if report is not None:
        report(f"{action}: left out {len(refused)} of {total} recordings ({share:.0%}; "
               f"min_share {min_share:g})")
    return tuple((rid, exc.reason) for rid, exc in refused)


# ---------------------------------------------------------------------------------------
# BVH
