"""What an alignment says about how a repetition was done: features per joint and segment.

A repetition is aligned to its template's reference with the online aligner (the same
recursion and joint weights the monitor follows with); the path says, for every input
frame, which reference frame and so which segment it corresponds to. Rotations are taken
**relative to each side's own rest pose** (the reference's first segment; the input frames
matched to it), so how a person happens to stand cancels out, and a joint's excursion from
rest is written as a rotation vector in degrees (x, y, z components in the joint's own
frame: for UI-PRMD's YXZ joint angles y is flexion, for the synthetic skeleton x).

Features of one repetition against one template (`feature_names` lists them):

- ``dev|joint|segment|axis``: mean over the path pairs in that reference segment of the
  input's excursion minus the reference's, per axis (signed degrees: where the input
  departs from the reference, and which way);
- ``dist|joint|segment``: mean rotation angle between the two rest-relative poses;
- ``rom|joint|axis``: the input's range of motion minus the reference's (over the part of
  the reference reached);
- ``time|segment``: log of the input's frames per reference frame in each segment, and
  ``time|all`` over the whole repetition;
- ``cost``: the alignment's D / L.

A joint whose data are mostly missing in the repetition (`Recording.missing`) gets weight 0
in the alignment and NaN features; the classifier's imputer fills them. A joint's held
(unmeasured) frames never enter its features.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..data.readers.uiprmd import UIPRMD_SEGMENTS
from ..data.rotations import angle_deg, from_wxyz
from ..data.skeleton import JOINTS
from ..dtw.batch import prefix_length
from ..dtw.labels import transfer_labels
from ..dtw.online import OnlineAligner
from .template import Template, relative, rest_pose

#: Share of a joint's frames that may be missing before it is left out of a repetition.
MOST_MISSING = 0.5
AXES_UIPRMD = ("abduction", "flexion", "rotation")
AXES_SYNTHETIC = ("flexion", "twist", "abduction")


def default_axis_names(joint_names: Sequence[str]) -> tuple[str, str, str]:
    """Words for the x, y, z components of a joint's rotation, by skeleton."""
    if set(joint_names) <= set(JOINTS):
        return AXES_SYNTHETIC
    if set(joint_names) <= set(UIPRMD_SEGMENTS):
        return AXES_UIPRMD
    return ("rotation about x", "rotation about y", "rotation about z")


def feature_names(template: Template, axis_names: Sequence[str] = ("x", "y", "z")
                  ) -> list[str]:
    """Names of the features `FeatureMaker.features` returns, in order."""
    joints, segs = template.joint_names, template.segment_names
    names = [f"dev|{j}|{s}|{a}" for s in segs for j in joints for a in axis_names]
    names += [f"dist|{j}|{s}" for s in segs for j in joints]
    names += [f"rom|{j}|{a}" for j in joints for a in axis_names]
    names += [f"time|{s}" for s in segs] + ["time|all", "cost"]
    return names


def rotvec_deg(q: np.ndarray) -> np.ndarray:
    """Rotation vectors in degrees (..., 3) of unit quaternions (..., 4) (sign invariant)."""
    q = np.asarray(q, dtype=np.float64)
    return np.degrees(from_wxyz(q.reshape(-1, 4)).as_rotvec()).reshape(q.shape[:-1] + (3,))


@dataclass(frozen=True)
class RepetitionAlignment:
    """A repetition aligned to a template's reference.

    `frames` are the input as aligned (mirrored when `mirrored`: the other side's
    execution, joints swapped into the reference's order); `used` the joints that took
    part (not mostly missing); `paths` the path after each prefix asked for."""

    frames: np.ndarray
    paths: dict
    costs: dict
    mirrored: bool
    used: np.ndarray
    held: np.ndarray | None = None


def align_repetition(template: Template, frames: np.ndarray, missing: np.ndarray | None = None,
                     prefixes: Sequence[float] = (1.0,), uniform: bool = False
                     ) -> RepetitionAlignment:
    """Align one repetition to `template` online and keep the path after each prefix share
    of its frames (1.0: the whole repetition). With a mirror template the side (as
    recorded or mirrored) with the lower D / L over the whole repetition is kept."""
    frames = np.asarray(frames, dtype=np.float64)
    k = len(template.joint_names)
    used = np.ones(k, dtype=bool)
    if missing is not None:
        used = np.asarray(missing).mean(axis=0) <= MOST_MISSING
    weights = np.ones(k) if uniform else np.asarray(template.weights, dtype=np.float64)
    stops = {p: prefix_length(len(frames), p, minimum=1) for p in prefixes}
    order = template.mirror_rule().order()
    best = None
    sides = [False, True] if template.mirror else [False]
    for mirror in sides:
        x = template.mirrored(frames) if mirror else frames
        u = used[order] if mirror else used
        held = None
        if missing is not None:
            held = np.asarray(missing, dtype=bool)
            held = held[:, order] if mirror else held
        w = np.where(u, weights, 0.0)
        if not w.any():
            raise ValueError("repetition: every joint with weight is missing")
        al = OnlineAligner(template.reference, w, path_weighting=template.path_weighting)
        paths, costs = {}, {}
        for t in range(len(x)):
            al.push(x[t])
            for p, n in stops.items():
                if n == t + 1:
                    a = al.alignment()
                    paths[p], costs[p] = a.path, a.normalized_cost
        cost = costs[max(prefixes)]
        if best is None or cost < best[0]:
            best = (cost, RepetitionAlignment(x, paths, costs, mirror, u, held))
    return best[1]


class FeatureMaker:
    """Features of repetitions against one template (see the module docstring).

    The reference's rest-relative excursions are computed once here."""

    def __init__(self, template: Template):
        self.template = template
        self.segments = np.asarray(template.segments)
        self.n_segments = len(template.segment_names)
        self.ref_rel = relative(template.rest, template.reference)
        self.ref_excursion = rotvec_deg(self.ref_rel)
        self.names = feature_names(template)

    def reference_profile(self) -> np.ndarray:
        """Mean excursion (S, K, 3) of the reference in each of its segments."""
        return np.stack([self.ref_excursion[self.segments == s].mean(axis=0)
                         if (self.segments == s).any()
                         else np.full(self.ref_excursion.shape[1:], np.nan)
                         for s in range(self.n_segments)])

    def relative_input(self, frames: np.ndarray, path: np.ndarray) -> np.ndarray:
        """The input frames on `path` relative to their own rest pose: the mean of the
        frames matched to the reference's first segment."""
        x = frames[: path[-1, 0] + 1]
        at_rest = path[self.segments[path[:, 1]] == self.segments[0], 0]
        return relative(rest_pose(x[np.unique(at_rest)]), x)

    def features(self, aligned: RepetitionAlignment, prefix: float = 1.0) -> np.ndarray:
        """One feature vector (len(names),) of an aligned repetition's `prefix`."""
        path = aligned.paths[prefix]
        qi, rj = path[:, 0], path[:, 1]
        seg_j = self.segments[rj]
        q_rel = self.relative_input(aligned.frames, path)
        a_q = rotvec_deg(q_rel)
        a_r = self.ref_excursion
        diff = a_q[qi] - a_r[rj]  # (P, K, 3)
        between = relative(self.ref_rel[rj], q_rel[qi])
        angle = angle_deg(between)  # (P, K)
        if aligned.held is not None:  # a joint's unmeasured frames say nothing about it
            off = aligned.held[qi]
            diff[off] = np.nan
            angle[off] = np.nan
            a_q = np.where(aligned.held[: len(q_rel), :, None], np.nan, a_q)
        s_n, k = self.n_segments, q_rel.shape[1]
        dev = np.full((s_n, k, 3), np.nan)
        dist = np.full((s_n, k), np.nan)
        with warnings.catch_warnings():  # all of a joint's pairs in a segment unmeasured
            warnings.simplefilter("ignore", RuntimeWarning)
            for s in range(s_n):
                on = seg_j == s
                if on.any():
                    dev[s] = np.nanmean(diff[on], axis=0)
                    dist[s] = np.nanmean(angle[on], axis=0)
            reached = a_r[: rj[-1] + 1]
            rom = (np.nanmax(a_q, axis=0) - np.nanmin(a_q, axis=0)
                   - np.ptp(reached, axis=0))  # (K, 3)
        labels = transfer_labels(path, self.segments, len(q_rel))
        ref_seg = self.segments[: rj[-1] + 1]
        timing = np.full(s_n + 1, np.nan)
        for s in range(s_n):
            n_ref = int((ref_seg == s).sum())
            if n_ref:
                timing[s] = np.log((int((labels == s).sum()) + 1) / (n_ref + 1))
        timing[s_n] = np.log(len(q_rel) / len(ref_seg))
        drop = ~aligned.used
        dev[:, drop] = np.nan
        dist[:, drop] = np.nan
        rom[drop] = np.nan
        return np.concatenate([dev.ravel(), dist.ravel(), rom.ravel(), timing,
                               [aligned.costs[prefix]]])


def from_early_rest(frames: np.ndarray) -> np.ndarray:
    """Rotations relative to the rest pose of the first tenth of the frames (where a
    repetition starts, when nothing else says where its rest is)."""
    return relative(rest_pose(frames[: max(1, len(frames) // 10)]), frames)


def free_features(frames: np.ndarray, frame_rate: float, missing: np.ndarray | None = None
                  ) -> np.ndarray:
    """The alignment-free baseline's features: per joint and axis the range of motion of
    the rotation vector relative to the first tenth of the repetition (degrees), and the
    duration (s). Mostly missing joints give NaN."""
    frames = np.asarray(frames, dtype=np.float64)
    a = rotvec_deg(from_early_rest(frames))
    if missing is not None:
        a = np.where(np.asarray(missing, dtype=bool)[..., None], np.nan, a)
    with warnings.catch_warnings():  # a joint never measured: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        rom = np.nanmax(a, axis=0) - np.nanmin(a, axis=0)
    if missing is not None:
        rom[np.asarray(missing).mean(axis=0) > MOST_MISSING] = np.nan
    return np.concatenate([rom.ravel(), [len(frames) / frame_rate]])
