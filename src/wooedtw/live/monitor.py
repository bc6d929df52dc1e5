"""`Monitor`: find, follow and tell apart repetitions in a continuous stream, live.

Design (detect with SPRING, follow with the paper's aligner):

1. **Rest.** The first `calibration_s` seconds of the stream are taken as the person at
   rest, and again every `still_s` seconds held still outside a repetition; every frame is
   expressed relative to the latest rest pose, and each template relative to its own (see
   `templates`), so static differences between people and between exercises (how the hands
   are held) leave the cost.
2. **Detect.** Every template, and its mirror image where `Template.mirror`, keeps a
   subsequence DTW state with a free start at every frame (SPRING, `_spring`). A repetition
   has begun when some variant has a path, started after the previous repetition ended,
   that has reached the template frame where the movement is `onset` of its way from rest,
   at a relative cost below `onset_factor`: its cost over what standing still would cost
   against the same template frames, so a pose held still (ratio about 1) never starts a
   repetition. The lowest ratio among the variants that qualify decides action and side.
3. **Follow.** From the detected start (the frame at which the match reached template
   frame `first_j`, minus those `first_j` frames: SPRING's own start is not defined over
   standing still, where the template's rest frames cost next to nothing), an
   `OnlineAligner` (the template's recursion and weights) replays the buffered frames and
   then takes one frame per push: its estimate gives the reference frame, segment and
   progress of every frame. While it follows, a variant whose path from the same start
   fits clearly better (`switch_ratio`) takes over; with an `ActionClassifier`
   (`classify`), the classifier alone changes the action: as soon as the repetition is
   detected (the rest-relative costs do not see how the arms are held throughout; its
   model for detection, `ActionClassifier.early`, learnt from such short windows), again
   half-way and at three quarters (by the estimate or by the time followed, whichever
   comes first: a follower of the wrong action may never get half-way; early in a
   movement a squat and a sit-to-stand look alike) and at the end. A follower that halts
   before the template's peak while the person holds still (`stall_s`) is abandoned: a
   change of stance between exercises, not a repetition.
4. **End.** The repetition ends when the estimate has stayed in the template's last
   segment for `settle_s` (about the length of a repetition's wrap-up at rest, so the
   report comes near its true last frame and the rest of the wrap-up cannot start a new
   match); it is abandoned (no event) if no variant matches any more (every relative cost
   above `abort_factor`) or it lasts longer than `max_length` times the template. The
   event's first frame is then read from the alignment: where it left the template's
   lead-in, minus the lead-in's length (stream frames before that were idle matched to
   the lead-in). One event per repetition, whatever the number of templates or starts.

A joint with a NaN or zero-length quaternion (occlusion, a lost marker) is held at its last
good value and left out of the detector's cost for that frame, and the frame says so
(`FrameResult.missing_joints`); a frame with no usable joint, or of the wrong size, is
counted as missing: the monitor holds its state and says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dtw.alignment import reference_layout
from ..dtw.online import OnlineAligner, bind_kernel
from ..settings import Settings
from . import _spring
from .templates import CONJUGATE, Template, relative, rest_pose

#: shares of the template (by the estimate or the time followed) at which the classifier
#: is asked while following: at once (the detector's relative costs cannot see how the arms
#: are held), half-way and at three quarters
ASK_AT = (0.0, 0.5, 0.75)


@dataclass(frozen=True)
class MonitorConfig(Settings):
    """Thresholds of the monitor (every field is a config key of ``monitor``).

    Attributes
    ----------
    calibration_s : float
        Seconds at the start of the stream taken as the person's rest pose.
    onset : float
        How far a match must reach into the template before the repetition counts as
        begun: the first template frame whose distance from the template's rest pose is
        this share of its largest (the movement is under way).
    onset_factor : float
        Largest relative cost of that match: its accumulated cost over what a person
        standing still at rest would cost against the same template frames (0 a perfect
        match, 1 no better than not moving); a template's own `Template.onset_factor`
        takes precedence.
    switch_ratio : float
        While following, another variant takes over if its relative cost from the same
        start is below this share of the followed one's.
    abort_factor : float
        A followed repetition whose relative cost rises above this is abandoned without an
        event.
    settle_s : float
        Seconds the estimate must stay in the last segment before the repetition ends
        (UI-PRMD's wrap-up phases last 0.45-0.5 s, median; F1 0.834 at 0.15 s, 0.966 at
        0.5 s on its sessions, docs/live.md).
    end_progress : float
        A repetition also ends when the estimate is past this share of the template and no
        joint has turned faster than `still_deg_s` for `settle_s` (the person is back at
        rest while the estimate lags behind).
    max_length : float
        A repetition longer than this many times its template is abandoned.
    stall_s, stall_share : float
        A followed repetition is abandoned (no event) when no joint has turned faster than
        `still_deg_s` for `stall_s` seconds while the estimate is short of `stall_share`
        of the way to the template's peak (the frame farthest from its rest): the person
        stands still in a new pose (a change of stance between exercises looks like a
        movement begun, but a repetition does not halt before its peak); the still pose
        becomes the rest pose.
    still_s, still_deg_s : float
        While no repetition is followed, every `still_s` seconds in which no joint turns
        faster than `still_deg_s` degrees per second make the mean pose of those seconds
        the new rest pose (people change how they stand between exercises).
    detector : {'movement', 'weighted'}
        Joint weights of the detector: how far each joint moves in the template
        ('movement'), or that times the template's own (CMA-ES) weights ('weighted'), for
        data whose templates carry large non-functional motion (the synthetic squats' head
        and hands); on UI-PRMD 'movement' detects better (docs/live.md).
    """

    section = "monitor"
    calibration_s: float = 1.0
    onset: float = 0.3
    onset_factor: float = 0.5
    switch_ratio: float = 0.8
    abort_factor: float = 0.9
    settle_s: float = 0.5
    end_progress: float = 0.8
    max_length: float = 3.0
    stall_s: float = 0.4
    stall_share: float = 0.45
    still_s: float = 0.25
    still_deg_s: float = 30.0
    detector: str = "movement"

    def check(self) -> None:
        if self.calibration_s <= 0 or self.settle_s < 0:
            raise ValueError("monitor: calibration_s must be > 0 and settle_s >= 0")
        if not 0 < self.end_progress <= 1:
            raise ValueError(f"monitor.end_progress: must be in (0, 1], got {self.end_progress}")
        if not 0 <= self.onset <= 1:
            raise ValueError(f"monitor.onset: must be in [0, 1], got {self.onset}")
        if not 0 < self.switch_ratio <= 1:
            raise ValueError("monitor.switch_ratio: must be in (0, 1]")
        if self.detector not in ("movement", "weighted"):
            raise ValueError(f"monitor.detector: {self.detector!r} is not movement or weighted")
        if self.stall_s <= 0 or not 0 <= self.stall_share <= 1:
            raise ValueError("monitor: stall_s must be > 0 and stall_share in [0, 1]")
        if self.onset_factor <= 0 or self.abort_factor <= 0 or self.max_length <= 1:
            raise ValueError("monitor: onset_factor, abort_factor must be > 0, max_length > 1")


@dataclass
class Repetition:
    """A repetition-end event: everything an app needs to give feedback.

    Attributes
    ----------
    action, side : str
        Template action, and 'as recorded' or 'mirrored'.
    first, last : int
        First and last stream frame of the repetition.
    detected, reported : int
        Stream frames at which the monitor said it began and that it ended.
    cost : float
        Mean local cost along the alignment; `cost_ratio` divides it by the template's
        cost scale (about 1 for a typical training repetition).
    duration_s, tempo : float
        Length in seconds, and that length over the reference's.
    segment_frames : dict
        Stream frames spent in each segment (by the alignment) against the reference's.
    reference_frames : list of int
        For each stream frame first..last, the reference frame the final alignment matches
        it to (the path's last cell in that frame): the repetition's labels as known once
        it has ended, which an app can keep for the session's record.
    verdict : dict, optional
        With an assessor for the action (`wooedtw.assess`): ``correct``,
        ``p_incorrect``, ``feedback`` (joint, segment, axis, degrees, z and a line of text
        for each deviation that stands out) and ``mirrored``.
    """

    action: str
    side: str
    first: int
    last: int
    detected: int
    reported: int
    cost: float
    cost_ratio: float
    duration_s: float
    tempo: float
    segment_frames: dict = field(default_factory=dict)
    reference_id: str = ""
    reference_frames: list = field(default_factory=list)
    verdict: dict | None = None

    def as_dict(self) -> dict:
        return {"event": "repetition", **{k: _plain(v) for k, v in self.__dict__.items()}}


@dataclass
class FrameResult:
    """What the monitor says of one frame: `state` is 'calibrating', 'idle', 'active' or
    'missing'; while active, the action, side, matching reference frame, its segment and
    the progress through the reference; `event` is set on the frame a repetition ends;
    `missing_joints` names the joints not measured in this frame (held at their last good
    value and left out of the detector's cost)."""

    frame: int
    state: str
    action: str | None = None
    side: str | None = None
    reference_frame: int | None = None
    segment: str | None = None
    progress: float | None = None
    event: Repetition | None = None
    missing_joints: list | None = None

    def as_dict(self) -> dict:
        return {k: _plain(v) for k, v in self.__dict__.items()
                if k != "event" and v is not None}


def _plain(v):
    """numpy scalars as Python numbers (for JSON)."""
    return v.item() if isinstance(v, np.generic) else v


class Monitor:
    """Find, follow and tell apart repetitions of several motor actions in one stream.

    Parameters
    ----------
    templates : sequence of Template
        One per action (same joints and frame rate).
    config : MonitorConfig, optional
    classifier : ActionClassifier, optional
        Tells the actions apart (from detection on, and at the end of a repetition).
    assessors : mapping of action -> wooedtw.assess.Assessor, optional
        Judge each repetition when it ends (`Repetition.verdict`); 4-6 ms once per
        repetition (on the frame it ends), not per frame.

    Examples
    --------
    >>> mon = Monitor(templates)                      # doctest: +SKIP
    >>> for frame in stream:                          # (K, 4) quaternions each
    ...     out = mon.push(frame)
    ...     if out.event: print(out.event.action, out.event.first, out.event.last)
    """

    def __init__(self, templates, config: MonitorConfig | None = None, classifier=None,
                 assessors=None):
        self.templates = list(templates)
        self.classifier = classifier
        self.assessors = dict(assessors or {})
        if set(self.assessors) - {t.action for t in self.templates}:
            raise ValueError(f"assessors: for actions {sorted(self.assessors)}, the "
                             f"templates {[t.action for t in self.templates]}")
        if classifier is not None and set(classifier.classes) - {t.action for t in templates}:
            raise ValueError(f"classifier: knows actions {list(classifier.classes)}, the "
                             f"templates {[t.action for t in templates]}")
        if not self.templates:
            raise ValueError("templates: need at least one")
        self.config = config or MonitorConfig()
        self.config.check()
        t0 = self.templates[0]
        for t in self.templates:
            if t.joint_names != t0.joint_names:
                raise ValueError(f"templates: {t.action!r} has other joints than "
                                 f"{t0.action!r}")
            if t.frame_rate != t0.frame_rate:
                raise ValueError(f"templates: {t.action!r} has another frame rate")
        self.joint_names = t0.joint_names
        self.n_joints = len(self.joint_names)
        self.frame_rate = t0.frame_rate
        self.variants = []  # (template index, side, rest-relative reference, weights)
        for ti, t in enumerate(self.templates):
            for side, ref, _, w in t.variants():
                self.variants.append((ti, side, ref, w))
        lengths = [v[2].shape[0] for v in self.variants]
        self._offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        # the detector weighs each joint by how far it moves in the template (mean 1): the
        # joints that carry the movement, not the ones that only add person-to-person noise;
        # ratios against standing still then compare across templates, which CMA-ES
        # weights (chosen for one action's segments) do not
        weighted = self.config.detector == "weighted"
        self._det_w = [detector_weights(ref, w if weighted else np.ones_like(w))
                       for _, _, ref, w in self.variants]
        self._refs = np.ascontiguousarray(np.concatenate(
            [reference_layout(ref, w) for (_, _, ref, _), w in zip(self.variants, self._det_w,
                                                                   strict=True)], axis=2))
        self._wsums = np.array([w.sum() for w in self._det_w])
        # how far each template frame is from the template's rest (a motionless person's
        # cost there), and its running sum: the yardstick of a match
        first_j, still, stall_j = [], [], []
        for (_, _, ref, _), w in zip(self.variants, self._det_w, strict=True):
            dev = np.maximum(w.sum() - np.abs(ref[:, :, 0]) @ w, 0.0)
            first_j.append(int(np.argmax(dev >= self.config.onset * dev.max())))
            still.append(np.maximum(np.cumsum(dev), 1e-9))
            stall_j.append(self.config.stall_share * int(np.argmax(dev)))
        self._first_j = np.array(first_j, dtype=np.int64)
        self._factor = np.array([self.config.onset_factor if self.templates[ti].onset_factor
                                 is None else self.templates[ti].onset_factor
                                 for ti, *_ in self.variants])
        self._stall_j = np.array(stall_j)
        self._still_cost = np.concatenate(still)
        self._prep = np.array([int(np.sum(np.asarray(self.templates[ti].segments) ==
                                          self.templates[ti].segments[0]))
                               for ti, *_ in self.variants], dtype=np.int64)
        # the follower's reference per variant: the pose, or pose and turning (a template
        # with `turning`); the stream's turning is computed once per frame for all of them
        follow = [fv for t in self.templates for fv in t.follower_variants()]
        turners = [t for t in self.templates if t.turning is not None]
        settings = {t.turning for t in turners}
        if len(settings) > 1:
            raise ValueError(f"templates: turning settings differ ({sorted(settings)}); the "
                             "stream's turning is computed once for all templates")
        self._turning = turners[0].turning_stream() if turners else None
        self._follow_refs = follow
        self._wide = np.array([ref.shape[1] > self.n_joints for ref, _ in follow])
        self._aligners = [OnlineAligner(ref, w, path_weighting=self.templates[ti].path_weighting)
                          for (ti, *_), (ref, w) in zip(self.variants, follow, strict=True)]
        buf = int(self.config.max_length * max(lengths)) + int(
            self.config.calibration_s * self.frame_rate) + 8
        self._buffer = np.zeros((buf, self.n_joints, 4))
        # the follower's frames: rest-relative pose, then its turning (with `turning`);
        # without turning they are the pose buffer itself
        self._buffer_f = (np.zeros((buf, 2 * self.n_joints, 4)) if self._turning
                          else self._buffer)
        self._absolute = np.zeros((buf, self.n_joints, 4))  # as received, for the classifier
        self._best_j = np.empty(len(self.variants), dtype=np.int64)
        self._best_cost = np.empty(len(self.variants))
        self._end_cost = np.empty(len(self.variants))
        self._scratch = np.empty((self.n_joints, 4))  # the frame, rest-relative
        self._seen = np.ones(self.n_joints, dtype=np.bool_)
        self._joint_w = np.ascontiguousarray(np.stack(self._det_w))
        self._still_n = max(2, int(round(self.config.still_s * self.frame_rate)))
        self._raw = np.zeros((self._still_n, self.n_joints, 4))
        self._acc = np.empty(self._offsets[-1])
        self._low = np.empty(1)
        # per variant, as plain Python values: the per-frame code reads them every frame
        self._tmpl_of = [self.templates[ti] for ti, *_ in self.variants]
        self._seg_of = [t.segments.tolist() for t in self._tmpl_of]
        self._rivals = [[u for u in range(len(self.variants)) if u != v and (
            classifier is None or self.variants[u][0] == self.variants[v][0])]
            for v in range(len(self.variants))]
        self._stall_n = self.config.stall_s * self.frame_rate
        self._settle_n = self.config.settle_s * self.frame_rate
        # the kernels' compiled entry points, found on their first calls (skips numba's
        # per-call type resolution: about 1 us a frame for these arguments)
        bind_kernel(self, "_relative", _spring.relative_frame)
        bind_kernel(self, "_turn", _spring.largest_turn)
        bind_kernel(self, "_step", _spring.step_all)
        self.reset()

    def reset(self) -> None:
        """Start a new stream (a new person or session): calibrate again."""
        self.n_frames = 0
        self.missing = 0
        self.incomplete = 0
        self._calib = []
        self._rest_conj = None
        self._unset = np.zeros(self.n_joints, dtype=bool)  # joints never measured yet
        self._any_unset = False
        self._scratch[:] = (1.0, 0.0, 0.0, 0.0)
        self._d = np.full(self._offsets[-1], np.inf)
        self._reach = np.full(self._offsets[-1], -1, dtype=np.int64)
        self._start = np.zeros(self._offsets[-1], dtype=np.int64)
        self._after = -1  # paths must start after this frame (the last repetition's end)
        self._active = None  # variant index being followed
        self._prev_ok = False  # whether the previous frame was one of the idle frames
        self._still = 0
        # step_all's arguments after `after`, the same arrays on every frame
        self._bound = (self._refs, self._wsums, self._offsets, self._still_cost, self._acc,
                       self._d, self._reach, self._start, self._first_j, self._best_j,
                       self._best_cost, self._end_cost, self._seen, self._joint_w,
                       self._factor, self._low)
        self.events: list[Repetition] = []
        if self._turning is not None:
            self._turning.reset()

    # -- per frame ------------------------------------------------------------------------

    def push(self, frame) -> FrameResult:
        """Take the next stream frame (K, 4) and say what it is."""
        t = self.n_frames
        self.n_frames = t + 1
        f = np.asarray(frame, dtype=np.float64)
        if f.shape != (self.n_joints, 4):
            return self._missing(t)
        n = len(self._absolute)
        if self._rest_conj is None:
            return self._calibrate(t, f)
        unseen = self._relative(self._rest_conj, f, self._scratch, self._seen)
        if unseen == self.n_joints:
            return self._missing(t)
        lost = None
        if unseen:  # joints not measured: held at their last good value, out of the cost
            self.incomplete += 1
            f = np.where(self._seen[:, None], f, self._absolute[(t - 1) % n])
            lost = [self.joint_names[k] for k in np.flatnonzero(~self._seen)]
        if self._any_unset:
            self._first_sight(f)
        rel = self._scratch
        # how far any joint turned since the previous frame (as received, held joints
        # filled in): stillness while idle and while following
        calm = self._turn(self._absolute[(t - 1) % n], f) * self.frame_rate <= \
            self.config.still_deg_s
        if self._active is None:
            self._learn_rest(f, calm)
        self._absolute[t % n] = f
        self._buffer[t % n] = rel
        if self._turning is not None:
            self._buffer_f[t % n] = self._turning.push(rel)
        chosen = self._step(rel, t, self._after, *self._bound)
        res = self._detect(t, chosen) if self._active is None else self._follow(t, calm)
        if lost:
            res.missing_joints = lost
        return res

    def _calibrate(self, t: int, f: np.ndarray) -> FrameResult:
        """Collect the first `calibration_s` seconds; each joint's rest is the mean of the
        frames it was measured in (a joint never measured gets its rest when first seen)."""
        norm = np.linalg.norm(f, axis=-1, keepdims=True)
        ok = np.isfinite(norm[:, 0]) & (norm[:, 0] > 1e-6)
        if not ok.any():
            return self._missing(t)
        n = len(self._absolute)
        unit = np.where(ok[:, None], f / np.where(ok[:, None], norm, 1.0), np.nan)
        self._calib.append(unit)
        self._absolute[t % n] = np.where(ok[:, None], unit, self._absolute[(t - 1) % n])
        if len(self._calib) >= self.config.calibration_s * self.frame_rate:
            frames = np.stack(self._calib)
            rest = np.tile([1.0, 0.0, 0.0, 0.0], (self.n_joints, 1))
            for k in range(self.n_joints):
                good = np.isfinite(frames[:, k, 0])
                if good.any():
                    rest[k] = rest_pose(frames[good, k][:, None])[0]
            self._unset = ~np.isfinite(frames[:, :, 0]).any(axis=0)
            self._any_unset = bool(self._unset.any())
            self._rest_conj = rest * CONJUGATE
            self._after = t
        res = FrameResult(t, "calibrating")
        if not ok.all():
            self.incomplete += 1
            res.missing_joints = [self.joint_names[k] for k in np.flatnonzero(~ok)]
        return res

    def _first_sight(self, f: np.ndarray) -> None:
        """A joint measured for the first time: its rest is that pose."""
        for k in np.flatnonzero(self._unset & self._seen):
            q = f[k] / np.linalg.norm(f[k])
            self._rest_conj[k] = q * CONJUGATE
            self._scratch[k] = (1.0, 0.0, 0.0, 0.0)
            self._unset[k] = False
        self._any_unset = bool(self._unset.any())

    def _missing(self, t: int) -> FrameResult:
        """A frame without any usable joint: hold the state; the buffers keep the last good
        pose for this frame, so a replay never sees a hole."""
        self.missing += 1
        n = len(self._buffer)
        self._buffer[t % n] = self._buffer[(t - 1) % n]
        if self._turning is not None:
            self._buffer_f[t % n] = self._buffer_f[(t - 1) % n]
        self._absolute[t % n] = self._absolute[(t - 1) % n]
        return FrameResult(t, "missing")

    def _learn_rest(self, f: np.ndarray, calm: bool) -> None:
        """Count frames held still; each `still_s` of them renews the rest pose."""
        fast = not (self._prev_ok and calm)
        self._prev_ok = True
        self._still = 0 if fast else self._still + 1
        self._raw[self._still % self._still_n] = f
        if self._still and self._still % self._still_n == 0:
            self._rest_from(self._raw)

    def _rest_from(self, frames: np.ndarray) -> None:
        """The mean pose of frames (T, K, 4) held still (as received) is the new rest."""
        rest = rest_pose(frames / np.linalg.norm(frames, axis=-1, keepdims=True))
        self._rest_conj = rest * CONJUGATE

    def _detect(self, t: int, best: int) -> FrameResult:
        """Variant `best` (from `_spring.step_all`; -1 none) has a match below its
        threshold: follow it."""
        if best < 0:
            return FrameResult(t, "idle")
        a = self._offsets[best]
        # the movement began about the template's lead-in before the path reached the
        # template frame `first_j` (the path's start is not defined over standing still)
        s = int(self._reach[a + self._best_j[best]]) - int(self._first_j[best])
        n = len(self._buffer)
        self._begin(best, max(self._after + 1, s, t - n + 1), t, t)
        return self._result(t, self._aligners[best].end)

    def _begin(self, v: int, first: int, t: int, detected: int) -> None:
        """Follow variant `v` from stream frame `first`: replay the buffered frames."""
        self._active = v
        self._first = first
        self._detected = detected
        self._settled = 0
        self._calm = 0
        self._asked = 0  # how many of ASK_AT the classifier has been asked at
        self._replay(v, first, t)

    def _replay(self, v: int, first: int, t: int):
        """Variant `v`'s aligner, reset and fed the buffered frames first..t."""
        al = self._aligners[v]
        al.reset()
        n = len(self._buffer)
        self._origin = max(first, t - n + 1)  # the alignment's stream frame 0
        for i in range(self._origin, t + 1):
            al.push(self._frame_for(v, self._buffer_f[i % n]))
        return al

    def _frame_for(self, v: int, frame: np.ndarray) -> np.ndarray:
        """The follower's frame of variant `v`: pose and turning, or the pose alone."""
        return frame if self._wide[v] else frame[: self.n_joints]

    def _follow(self, t: int, calm: bool) -> FrameResult:
        v = self._active
        al = self._aligners[v]
        j = al.push(self._frame_for(v, self._buffer_f[t % len(self._buffer_f)]))
        cfg = self.config
        # a variant that fits clearly better from (about) the same start takes over (no
        # match: cost inf)
        if self._rivals[v]:
            cost = self._best_cost.tolist()
            for u in self._rivals[v]:
                if cost[u] < cfg.switch_ratio * cost[v]:
                    self._begin(u, self._first, t, self._detected)
                    v, al = u, self._aligners[u]
                    j = al.end
                    break
        tmpl = self._tmpl_of[v]
        asked = self._asked
        if self.classifier is not None and asked < len(ASK_AT) and (
                max(j, t - self._first) >= ASK_AT[asked] * tmpl.n_frames):
            # at once, half-way and three quarters: the classifier may correct the action
            # (early on, a squat and a sit to stand look alike; by three quarters the peak
            # pose is in); by the estimate or by the time followed, whichever comes first
            u = self._variant_of(self.classifier.predict(self._recent(self._first, t),
                                                         early=asked == 0), v)
            if u != v:
                self._begin(u, self._first, t, self._detected)
                v, al = u, self._aligners[u]
                j = al.end
                tmpl = self._tmpl_of[v]
            self._asked = asked + 1
        self._calm = self._calm + 1 if calm else 0
        if self._calm >= self._stall_n and j < self._stall_j[v]:
            # halted before the peak: a new stance, not a repetition; stand there now
            n = len(self._absolute)
            self._stop(t)
            self._rest_from(self._absolute[np.arange(t - self._calm + 1, t + 1) % n])
            return FrameResult(t, "idle")
        # abandon on the detector's view of this match (no backtrace per frame)
        if self._low[0] > cfg.abort_factor or (
                t - self._first > cfg.max_length * tmpl.n_frames):
            self._stop(t)
            return FrameResult(t, "idle")
        res = self._result(t, j)
        seg = self._seg_of[v]
        self._settled = self._settled + 1 if seg[j] == seg[-1] else 0
        # back at rest: settled in the last segment, or nearly through and held still (an
        # estimate that lags on the way back may never reach the last segment)
        need = self._settle_n
        if self._settled >= need or (self._calm >= need and j >= cfg.end_progress * (
                tmpl.n_frames - 1)):
            res.event = self._event(t, al.alignment())
            self._stop(t)
        return res

    def _recent(self, first: int, t: int) -> np.ndarray:
        n = len(self._absolute)
        return self._absolute[np.arange(max(first, t - n + 1), t + 1) % n]

    def _variant_of(self, action: str, current: int) -> int:
        """The variant of `action` that fits best now (the current one if it is one)."""
        if self._tmpl_of[current].action == action:
            return current
        mine = [u for u, t in enumerate(self._tmpl_of) if t.action == action]
        return min(mine, key=lambda u: self._best_cost[u])

    def _stop(self, t: int) -> None:
        self._active = None
        self._prev_ok = False
        self._still = 0
        self._after = t
        self._d[:] = np.inf  # no path may reach back into this repetition

    def _result(self, t: int, j: int) -> FrameResult:
        """The frame of the followed variant, matched to its reference frame `j`."""
        v = self._active
        side = self.variants[v][1]
        tmpl = self._tmpl_of[v]
        return FrameResult(t, "active", tmpl.action, side, j,
                           tmpl.segment_names[self._seg_of[v][j]], j / max(tmpl.n_frames - 1, 1))

    def _event(self, t: int, a) -> Repetition:
        v = self._active
        # the alignment shows where the movement left the template's lead-in: stream frames
        # before that beyond the lead-in's own length were idle (a start found early); the
        # event, its action, cost, segments and verdict are of the frames from there on
        first = self._trimmed(v, a)
        best = v
        if self.classifier is not None:  # the whole movement is in now: the classifier
            best = self._variant_of(self.classifier.predict(self._recent(first, t)), v)
        elif np.isfinite(self._end_cost).any():  # or the best complete match of all variants
            u = int(np.argmin(self._end_cost))
            best = u if self._end_cost[u] < self._end_cost[v] else v
        if best != v:
            v = best
            a = self._replay(v, first, t).alignment()
            first = self._trimmed(v, a)
        path = a.path[a.path[:, 0] >= first - self._origin]
        mean = a.cost / max(a.length, 1) if first == self._origin else self._mean_cost(v, path)
        side, tmpl = self.variants[v][1], self._tmpl_of[v]
        seg = np.asarray(tmpl.segments)
        labels = seg[path[:, 1]]
        spent = {}
        for k, name in enumerate(tmpl.segment_names):
            frames = np.unique(path[labels == k, 0]).size
            spent[name] = {"input": int(frames), "reference": int(np.sum(seg == k))}
        n = t - first + 1
        ev = Repetition(tmpl.action, side, first, t, self._detected, t, float(mean),
                        float(mean / tmpl.cost_scale), n / self.frame_rate,
                        n / tmpl.n_frames, spent, tmpl.reference_id,
                        frame_matches(path).tolist())
        if tmpl.action in self.assessors:  # the frames as received, not rest-relative
            ev.verdict = self.assessors[tmpl.action].assess(self._recent(first, t)).as_dict()
        self.events.append(ev)
        return ev

    def _mean_cost(self, v: int, path: np.ndarray) -> float:
        """Mean local cost of the follower of variant `v` over alignment cells `path`
        (stream frames counted from the replay's first)."""
        ref, w = self._follow_refs[v]
        n = len(self._buffer_f)
        frames = self._buffer_f[(self._origin + path[:, 0]) % n][:, : ref.shape[1]]
        dots = np.abs(np.einsum("pkc,pkc->pk", frames, ref[path[:, 1]]))
        return float(np.mean((1.0 - dots) @ w))

    def _trimmed(self, v: int, a) -> int:
        """The stream frame where the movement began by alignment `a` of variant `v` (from
        the replay's first frame): where the path left the lead-in, less its length."""
        lead = int(np.argmax(a.path[:, 1] >= self._prep[v]))
        return self._origin + max(0, int(a.path[lead, 0]) - int(self._prep[v]))


def frame_matches(path: np.ndarray) -> np.ndarray:
    """Per stream frame of a warping path (i, j), in order, the reference frame j of its
    last cell (a DTW path visits every stream frame)."""
    return path[np.flatnonzero(np.diff(path[:, 0], append=path[-1, 0] + 1)), 1]


def detector_weights(reference_rel: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per joint, the largest local cost of the rest-relative template against its rest,
    ``max_j (1 - |w_j|)``, times the template's own joint weight (which keeps joints with
    large non-functional motion, such as hands, out), scaled to mean 1; a joint that never
    moves gets a small floor."""
    peak = (1.0 - np.abs(reference_rel[:, :, 0])).max(axis=0)
    peak = np.maximum(peak, 0.02 * peak.max()) * np.maximum(weights, 0.0)
    return peak / peak.mean() if peak.mean() > 0 else np.ones_like(peak)


def best_match_cost(template: Template, recording) -> float:
    """Mean local cost of a recording's best subsequence match to a template (its best
    variant), each relative to its own rest pose: what a typical repetition costs."""
    seg = np.asarray(recording.segments)
    rest = rest_pose(recording.rotations[seg == seg[0]])
    rel = relative(rest, recording.rotations)
    best = np.inf
    for _, ref, _, w in template.variants():
        refs = reference_layout(ref, w)
        m = ref.shape[0]
        ones = np.arange(1.0, m + 1)  # per template frame: the mean local cost
        d = np.full(m, np.inf)
        acc = np.empty(m)
        length = np.zeros(m, dtype=np.int64)
        start = np.zeros(m, dtype=np.int64)
        bj = np.empty(1, dtype=np.int64)
        bc = np.empty(1)
        wsum, offsets, first_j, end = np.array([w.sum()]), np.array([0, m]), np.array(
            [m - 1]), np.empty(1)
        seen = np.ones(ref.shape[1], dtype=np.bool_)
        no_limit, low = np.full(1, np.inf), np.empty(1)
        for t in range(len(rel)):
            _spring.step_all(np.ascontiguousarray(rel[t]), t, -1, refs, wsum, offsets, ones,
                             acc, d, length, start, first_j, bj, bc, end, seen, w[None],
                             no_limit, low)
            best = min(best, bc[0])
    return float(best)


class SpringMonitor(Monitor):
    """The alternative of plain SPRING (Sakurai et al. 2007): a repetition is reported when
    a variant's complete match (the whole template, from a free start) has a relative cost
    below `onset_factor` and has not improved for `settle_s`; the action is the
    classifier's (or the best match's). It knows a repetition only once it is over, so it
    says 'idle' for every frame: the live labels are what following adds."""

    def push(self, frame) -> FrameResult:
        res = super().push(frame)
        return res if res.state in ("missing", "calibrating") else FrameResult(res.frame,
                                                                              "idle",
                                                                              event=res.event)

    def reset(self) -> None:
        super().reset()
        self._cand = None  # (ratio, variant, start, end)

    def _detect(self, t: int, best: int = -1) -> FrameResult:
        # the lowest complete match among those below their template's threshold
        v = int(np.argmin(np.where(self._end_cost <= self._factor, self._end_cost, np.inf)))
        ratio = self._end_cost[v]
        if ratio <= self._factor[v] and (self._cand is None or ratio < self._cand[0]):
            first = int(self._reach[self._offsets[v + 1] - 1]) - int(self._first_j[v])
            self._cand = (ratio, v, max(first, self._after + 1), t)
        if self._cand is None or t - self._cand[3] < self.config.settle_s * self.frame_rate:
            return FrameResult(t, "idle")
        ratio, v, first, last = self._cand
        self._cand = None
        if self.classifier is not None:
            v = self._variant_of(self.classifier.predict(self._recent(first, last)), v)
        side, tmpl = self.variants[v][1], self._tmpl_of[v]
        n = last - first + 1
        ev = Repetition(tmpl.action, side, first, last, t, t, float(ratio), float(ratio),
                        n / self.frame_rate, n / tmpl.n_frames, {}, tmpl.reference_id)
        self.events.append(ev)
        self._after = last
        self._d[:] = np.inf
        return FrameResult(t, "idle", event=ev)
