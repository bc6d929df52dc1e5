"""One template: what a monitor knows of one motor action.

A template is one reference repetition with everything needed to find, follow and judge
that action in a stream: its rotations and rest pose, joint weights, per-frame segments
and their names, the recursion of the follower, whether the mirrored execution counts
too, and the cost scale of training repetitions (`Repetition.cost_ratio` divides by it).

Costs are computed on rotations **relative to a rest pose** (the reference's own standing
frames for the template, the person's first idle second for a stream), so that how a
person happens to hold the hands while standing cancels out of the cost.
"""

from __future__ import annotations

import json
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import as_rotations, as_weights
from ..data.channels import Channel, rotation_channels
from ..data.features import TurningStream, lag_frames, turning
from ..data.mirroring import LEGACY_AXIS, Reflection
from ..data.recording import Dataset
from ..data.rotations import rest_pose
from ..dtw.spring import subsequence

#: Multiplying a unit quaternion (w, x, y, z) by this gives its conjugate, the inverse.
CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])


def relative(rest: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """``rest^-1 * q`` per joint for frames (..., K, 4)."""
    r = np.asarray(rest) * CONJUGATE
    q = np.asarray(frames)
    a, b, c, e = (r[..., i] for i in range(4))
    w, x, y, z = (q[..., i] for i in range(4))
    return np.stack([a * w - b * x - c * y - e * z, a * x + b * w + c * z - e * y,
                     a * y - b * z + c * w + e * x, a * z + b * y - c * x + e * w], axis=-1)


def _unit(x, name: str, ndim: int) -> np.ndarray:
    """Checked unit quaternions, kept as they are (a file read back gives the same bits)."""
    a = as_rotations(x, name, ndim=ndim, normalise=False)
    worst = float(np.abs(np.sqrt(np.einsum("...c,...c->...", a, a)) - 1).max())
    if worst > 1e-6:
        raise ValueError(f"{name}: not unit quaternions (a norm is off 1 by {worst:.3g})")
    return a


@dataclass(frozen=True)
class Template:
    """One motor action as a monitor knows it (see the module docstring).

    Attributes
    ----------
    action : str
    reference : ndarray, shape (m, K, 4)
        The reference repetition (unit quaternions), as recorded.
    segments : ndarray of int, shape (m,)
    segment_names : tuple of str
    joint_names : tuple of str
    weights : ndarray, shape (K,)
    frame_rate : float
    reference_id : str
    path_weighting : bool
        Recursion of the follower (plain OE-DTW if False).
    mirror : bool
        Also recognise the mirrored execution (other leg or arm leading).
    cost_scale : float
        Median over training repetitions of the mean local cost of their best match to
        the follower (`best_match_cost`): `Repetition.cost_ratio` divides by it.
    turning : (float, float), optional
        ``(lag_s, gain)``: the follower also compares how each joint is turning
        (`wooedtw.data.features.turning`, computed online by `TurningStream`), with
        `turning_weights`; the detector and the assessor keep the pose and `weights`.
    turning_weights : ndarray, shape (2 K,), optional
        The follower's weights of the pose and then the turning pseudo-joints (CMA-ES
        weights of the study's ``weights-cma-turning-plain.json``).
    onset_factor : float, optional
        This template's detection threshold (`MonitorConfig.onset_factor`, which applies
        where it is None): actions differ in how closely people repeat them.
    rest_relative : bool
        Compare rotations relative to a rest pose (the template's own, the stream's
        learnt one), which removes how a person happens to stand; False for channels that
        need no rest (an inertial unit's triads in its own frame), which the monitor then
        compares as they come, so a stream may start mid-exercise. `rest` is then only
        the yardstick's pose of standing still.
    execution : str
        The execution type the template shows (``correct``, ``too fast``, ...; "" if one
        kind only): with templates per type, every event says which fitted.
    channels : tuple of Channel
        What each of the K columns is (`wooedtw.data.channels`: rotation, vector, angular
        rate, with its scale); empty: every column is a joint's rotation.
    reflection : Reflection, optional
        How the joints mirror (`wooedtw.data.mirroring`; the data set's, see
        `Dataset.mirror`); None: the rule before 0.4, every joint's y axis, which a
        templates file written then implies.
    detector_weights : ndarray, shape (K,), optional
        The detector's joint weights of this template (as recorded; mirrored with the
        joints), where it was made with them (`wooedtw.live.own`: how far each joint
        moves, discounted by how differently the template's other executions move it);
        None: the detector's own rule (`MonitorConfig.detector`).
    own_costs : tuple of float
        The whole-body cost (`wooedtw.live.open_set.own_cost`) of each of the action's
        other executions in the template recordings against this template: the spread
        of its own executions, by which the monitor rejects a repetition that is not of
        this action (`MonitorConfig.reject_factor`); empty: it rejects nothing.
    """

    action: str
    reference: np.ndarray
    segments: np.ndarray
    segment_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    weights: np.ndarray
    frame_rate: float
    reference_id: str = ""
    path_weighting: bool = False
    mirror: bool = False
    cost_scale: float = 1.0
    rest: np.ndarray = field(default=None, repr=False)
    turning: tuple[float, float] | None = None
    turning_weights: np.ndarray | None = field(default=None, repr=False)
    onset_factor: float | None = None
    rest_relative: bool = True
    execution: str = ""
    channels: tuple = ()
    reflection: Reflection | None = None
    detector_weights: np.ndarray | None = field(default=None, repr=False)
    own_costs: tuple[float, ...] = ()

    def __post_init__(self):
        k = len(self.joint_names)
        name = f"template {self.action!r}"
        object.__setattr__(self, "reference", _unit(self.reference, f"{name}: reference", 3))
        if self.reference.shape[1] != k:
            raise ValueError(f"{name}: reference has {self.reference.shape[1]} joints, "
                             f"{k} joint names")
        object.__setattr__(self, "weights", as_weights(self.weights, k, f"{name}: weights"))
        if not self.weights.sum() > 0:
            raise ValueError(f"{name}: weights are all zero (no joint would count)")
        if len(set(self.joint_names)) != k:
            dup = next(j for j in self.joint_names if list(self.joint_names).count(j) > 1)
            raise ValueError(f"{name}: joint {dup!r} named twice")
        seg = np.asarray(self.segments)
        if seg.shape != (self.reference.shape[0],) or not np.issubdtype(seg.dtype, np.integer):
            raise ValueError(f"{name}: segments must be {self.reference.shape[0]} integers, "
                             f"one per reference frame, got shape {seg.shape}")
        outside = (seg < 0) | (seg >= len(self.segment_names))
        if outside.any():
            raise ValueError(f"{name}: segment index {int(seg[outside][0])} out of range for "
                             f"{len(self.segment_names)} segment names")
        if (np.diff(seg) < 0).any():
            back = int(np.flatnonzero(np.diff(seg) < 0)[0]) + 1
            raise ValueError(f"{name}: segments run backwards at reference frame {back} "
                             f"({self.segment_names[seg[back - 1]]} -> "
                             f"{self.segment_names[seg[back]]})")
        for key, top in (("frame_rate", 100_000.0), ("cost_scale", 1e6)):
            value = getattr(self, key)
            if not (isinstance(value, numbers.Real) and np.isfinite(value)
                    and 0 < value <= top):
                raise ValueError(f"{name}: {key} must be a positive number up to {top:g}, "
                                 f"got {value!r}")
        if self.rest is not None:
            object.__setattr__(self, "rest", _unit(self.rest, f"{name}: rest", 2))
            if self.rest.shape[0] != k:
                raise ValueError(f"{name}: rest has {self.rest.shape[0]} joints, {k} joint "
                                 "names")
        if self.turning is not None and not (
                len(self.turning) == 2 and all(np.isfinite(x) and x > 0 for x in self.turning)):
            raise ValueError(f"{name}: turning must be (lag_s, gain), both positive, got "
                             f"{self.turning}")
        if (self.turning is None) != (self.turning_weights is None):
            raise ValueError(f"template {self.action!r}: turning and turning_weights go "
                             "together")
        if self.turning is not None and np.shape(self.turning_weights) != (2 * k,):
            raise ValueError(f"template {self.action!r}: turning_weights must have 2 x {k} "
                             f"values (pose, then turning), got {np.shape(self.turning_weights)}")
        if self.channels and len(self.channels) != k:
            raise ValueError(f"template {self.action!r}: {len(self.channels)} channels for "
                             f"{k} joint names")
        if self.onset_factor is not None and not (np.isfinite(self.onset_factor)
                                                  and self.onset_factor > 0):
            raise ValueError(f"template {self.action!r}: onset_factor must be > 0, got "
                             f"{self.onset_factor}")
        if self.detector_weights is not None:
            dw = as_weights(self.detector_weights, k, f"{name}: detector_weights")
            if not dw.sum() > 0:
                raise ValueError(f"{name}: detector_weights are all zero")
            object.__setattr__(self, "detector_weights", dw)
        try:
            costs = np.asarray(self.own_costs, dtype=np.float64).ravel()
        except (TypeError, ValueError):
            costs = np.array([np.nan])
        if not (np.isfinite(costs).all() and (costs >= 0).all()):
            raise ValueError(f"{name}: own_costs must be finite numbers >= 0, got "
                             f"{list(self.own_costs)[:4]}")
        object.__setattr__(self, "own_costs", tuple(float(c) for c in costs))
        if self.reflection is not None and self.reflection.joint_names != self.joint_names:
            raise ValueError(f"{name}: the reflection's joints are not the template's")
        if self.rest is None:
            first = np.flatnonzero(np.asarray(self.segments) == self.segments[0])
            object.__setattr__(self, "rest", rest_pose(self.reference[first]))

    @property
    def n_frames(self) -> int:
        return int(self.reference.shape[0])

    def channel_list(self) -> tuple[Channel, ...]:
        """The channels, rotations named by the joints where none are given."""
        return self.channels or rotation_channels(self.joint_names)

    def mirror_rule(self) -> Reflection:
        """`reflection`, or the rule before 0.4 where the template has none."""
        return self.reflection or Reflection.of(
            self.joint_names, LEGACY_AXIS, "before 0.4: every joint's y axis")

    def mirrored(self, frames: np.ndarray) -> np.ndarray:
        """Frames (..., K, 4) as the other side would show them (`mirror_rule`)."""
        return self.mirror_rule().apply(frames)

    def compared(self, rest: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """Frames as this template compares them: relative to `rest` if `rest_relative`,
        else as they are."""
        return relative(rest, frames) if self.rest_relative else np.asarray(frames)

    def variants(self) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
        """(side, reference as compared, rest, weights) as recorded and, with `mirror`,
        mirrored (the reference rest-relative, or as it is without `rest_relative`)."""
        out = [("as recorded", self.compared(self.rest, self.reference), self.rest,
                self.weights)]
        if self.mirror:
            order = self.mirror_rule().order()
            ref, rest = self.mirrored(self.reference), self.mirrored(self.rest)
            out.append(("mirrored", self.compared(rest, ref), rest, self.weights[order]))
        return out

    def still_pose(self, rest: np.ndarray) -> np.ndarray:
        """What a person at rest looks like in the compared frames: the identity for
        rest-relative frames, else the rest pose itself."""
        if self.rest_relative:
            return np.tile([1.0, 0.0, 0.0, 0.0], (len(self.joint_names), 1))
        return np.asarray(rest)

    def with_turning(self, frames: np.ndarray) -> np.ndarray:
        """Frames (T, K, 4) as the follower compares them: with their turning
        pseudo-joints appended (T, 2 K, 4) when the template has `turning`."""
        if self.turning is None:
            return frames
        lag = lag_frames(self.turning[0], self.frame_rate)
        return np.concatenate([frames, turning(frames, lag, self.turning[1])], axis=1)

    def turning_stream(self) -> TurningStream:
        """`with_turning` one frame at a time, for a live stream (needs `turning`)."""
        return TurningStream(lag_frames(self.turning[0], self.frame_rate), self.turning[1])

    def follower_variants(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(reference, weights) of the follower per variant, in `variants` order: the
        rest-relative reference and `weights`, or with `turning` the reference with its
        turning pseudo-joints appended and `turning_weights` (mirrored with the joints)."""
        out = []
        k = len(self.joint_names)
        for side, ref, _, w in self.variants():
            if self.turning is None:
                out.append((ref, w))
                continue
            tw = np.asarray(self.turning_weights, dtype=np.float64)
            if side == "mirrored":
                order = self.mirror_rule().order()
                tw = tw[np.concatenate([order, order + k])]
            out.append((self.with_turning(ref), tw))
        return out

    def as_dict(self) -> dict:
        extra = {} if self.turning is None else {
            "turning": list(self.turning), "turning_weights": self.turning_weights.tolist()}
        if self.onset_factor is not None:
            extra["onset_factor"] = self.onset_factor
        if not self.rest_relative:
            extra["rest_relative"] = False
        if self.execution:
            extra["execution"] = self.execution
        if self.channels:
            extra["channels"] = [c.as_dict() for c in self.channels]
        if self.reflection is not None:
            extra["mirror_axes"] = self.reflection.as_dict()
        if self.detector_weights is not None:
            extra["detector_weights"] = self.detector_weights.tolist()
        if self.own_costs:
            extra["own_costs"] = list(self.own_costs)
        return {**extra, "action": self.action, "reference_id": self.reference_id,
                "segment_names": list(self.segment_names),
                "frame_rate": self.frame_rate, "path_weighting": self.path_weighting,
                "mirror": self.mirror, "cost_scale": self.cost_scale,
                "weights": self.weights.tolist(), "segments": np.asarray(
                    self.segments).astype(int).tolist(),
                "rest": self.rest.tolist(), "reference": self.reference.tolist()}

    @classmethod
    def from_dict(cls, d: dict, joint_names: Sequence[str], where: str) -> Template:
        if not isinstance(d, dict):
            raise ValueError(f"{where}: a template is not a JSON object")
        name = f"template {d.get('action')!r}"
        num, arr, flag = _reader(d, f"{where}: {name}")
        try:
            ref = arr("reference")
            k = len(joint_names)
            if ref.ndim != 3 or ref.shape[1:] != (k, 4):
                raise ValueError(f"{name}: reference has shape {ref.shape}, expected (m, "
                                 f"{k}, 4)")
            names = d.get("segment_names")
            if not (isinstance(names, list) and names
                    and all(isinstance(x, str) for x in names)):
                raise ValueError(f"{name}: segment_names must be a list of names, got "
                                 f"{json.dumps(names)[:40]}")
            segments = arr("segments")
            if not (segments == np.round(segments)).all():
                raise ValueError(f"{name}: segments must be whole numbers")
            turning = arr("turning") if d.get("turning") else None
            t = cls(str(d["action"]), ref, segments.astype(np.int64),
                    tuple(str(x) for x in d["segment_names"]), tuple(joint_names),
                    arr("weights"), num("frame_rate"), str(d.get("reference_id", "")),
                    flag("path_weighting"), flag("mirror"), num("cost_scale"), arr("rest"),
                    tuple(float(x) for x in turning) if turning is not None else None,
                    arr("turning_weights") if turning is not None else None,
                    num("onset_factor") if d.get("onset_factor") is not None else None,
                    flag("rest_relative", True), str(d.get("execution", "")),
                    tuple(Channel.from_dict(c, where) for c in d.get("channels") or ()),
                    Reflection.from_dict(d["mirror_axes"], joint_names, where)
                    if d.get("mirror_axes") else None,
                    arr("detector_weights") if d.get("detector_weights") is not None else None,
                    tuple(arr("own_costs").ravel()) if d.get("own_costs") else ())
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{where}: template is missing or has a bad {exc}") from None
        except ValueError as exc:  # the template's checks name it
            raise ValueError(f"{where}: {exc}") from None
        if t.segments.shape != (ref.shape[0],) or t.weights.shape != (k,):
            raise ValueError(f"{where}: template {t.action!r}: segments or weights do not "
                             "fit the reference")
        return t


def _reader(d: dict, where: str):
    """Getters of a templates file's values that refuse what is not of the kind: a number
    (not a boolean, a string or one of hundreds of digits), an array of numbers, a
    boolean (not the string "false")."""
    def bad(key, got):
        return ValueError(f"{key} must be {got}, got {json.dumps(d.get(key))[:40]}")

    def num(key):
        v = d[key]
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise bad(key, "a number")
        try:
            v = float(v)
        except OverflowError:
            raise bad(key, "a finite number") from None
        if not np.isfinite(v):
            raise bad(key, "a finite number")
        return v

    def arr(key):
        v = d[key]

        def plain(x, depth=0):
            if isinstance(x, list):
                return depth < 4 and all(plain(y, depth + 1) for y in x)
            return not isinstance(x, bool) and isinstance(x, int | float)

        if not plain(v):
            raise bad(key, "a list of numbers")
        try:
            a = np.asarray(v, dtype=np.float64)
        except (OverflowError, ValueError):
            raise bad(key, "a regular list of finite numbers") from None
        if not np.isfinite(a).all():
            raise bad(key, "a list of finite numbers")
        return a

    def flag(key, default=None):
        v = d.get(key, default) if default is not None else d[key]
        if not isinstance(v, bool):
            raise bad(key, "true or false")
        return v

    return num, arr, flag


def make_template(ds: Dataset, reference_id: str, weights, training_ids: Sequence[str], *,
                  path_weighting: bool = False, mirror: bool = False,
                  action: str | None = None, turning: tuple[float, float] | None = None,
                  turning_weights=None) -> Template:
    """A template from a study's reference and weights (with `turning` and
    `turning_weights`, a follower on pose and turning); its cost scale from the training
    repetitions (each relative to its own rest pose, best subsequence match). The data
    set's channels and whether they are compared rest-relative, and the reference's
    execution type, go with it."""
    ref = ds[reference_id]
    t = Template(action or ds.action, ref.rotations, np.asarray(ref.segments),
                 tuple(ds.segment_names), tuple(ds.joint_names),
                 np.asarray(weights, dtype=np.float64), ref.frame_rate, reference_id,
                 path_weighting, mirror, turning=None if turning is None else
                 tuple(float(x) for x in turning),
                 turning_weights=None if turning_weights is None else
                 np.asarray(turning_weights, dtype=np.float64),
                 rest_relative=ds.rest_relative, execution=ref.execution,
                 channels=tuple(ds.channels),
                 reflection=ds.mirror() if mirror else ds.reflection)
    costs = [best_match_cost(t, ds[rid]) for rid in training_ids if rid != reference_id]
    return replace(t, cost_scale=float(np.median(costs)) if costs else 1.0)


def best_match_cost(template: Template, recording) -> float:
    """Mean local cost of a recording's best subsequence match to the template's follower
    (its best variant; pose and turning with `turning`), each relative to its own rest
    pose: what a typical repetition costs the follower."""
    seg = np.asarray(recording.segments)
    rest = rest_pose(recording.rotations[seg == seg[0]])
    frames = template.with_turning(template.compared(rest, recording.rotations))
    return float(min(subsequence(frames, ref, w).ratio
                     for ref, w in template.follower_variants()))
