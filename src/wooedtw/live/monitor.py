"""`Monitor`: find, follow and tell apart repetitions in a continuous stream, live.

Detect with SPRING, follow with the paper's aligner, judge at the end, in four parts a
reader can take one at a time:

1. **Rest** (`rest.RestTracker`): every `still_s` seconds held still outside a
   repetition (each joint's turn over `still_lag_s` under `still_deg_s`) are the person at
   rest; every frame is expressed relative to the latest rest pose and each template
   relative to its own (`template`), so static differences between people and exercises
   (how the hands are held) leave the cost. Until the stream has stood still, the rest is
   the templates' own (their mean): a stream that starts mid-exercise is compared as it
   comes (``rest: start`` takes the first `calibration_s` seconds instead).
2. **Detect** (`detector.Detector`): every template variant (as recorded, and mirrored
   where `Template.mirror`) keeps a subsequence DTW state with a free start at every
   frame (`wooedtw.dtw.Spring`); a repetition has begun when a match started after the
   previous repetition has reached the template frame where the movement is `onset` of
   its way from rest, at a cost below `onset_factor` times what standing still would
   cost. The lowest such ratio decides action and side.
3. **Follow** (`follower.Follower`): from the detected start an `OnlineAligner` (the
   template's recursion and weights) replays the buffered frames, then takes one frame per
   push; its estimate gives every frame's reference frame, segment and progress. A better
   fitting variant or the classifier may change the action; a halt before the peak is a
   change of stance; the repetition ends when the estimate has settled in the last
   segment (`settle_s`), with one `Repetition` event, whatever the number of templates,
   that ends at the repetition's own end (``end: own``), so the next one may have begun.
4. **Judge** (`open_set`): a repetition whose whole body moves unlike the template's own
   executions (its whole-body cost over the template's yardstick above `reject_factor`)
   is not that action: it is kept in `Monitor.rejected`, not counted as an event.

A joint with a NaN or zero-length quaternion (occlusion, a lost marker) is held at its last
good value and left out of the detector's cost for that frame, and the frame says so
(`FrameResult.missing_joints`); a frame with no usable joint, or of the wrong size, is
counted as missing: the monitor holds its state and says so.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from ..data.channels import motion_arrays
from ..data.rotations import rest_pose
from ..dtw.alignment import align
from ..dtw.online import bind_kernel
from ..settings import Settings
from . import _kernels
from .detector import Detector, detector_weights, variants_of
from .events import FrameResult, Repetition, frame_matches
from .follower import ASK_AT, Follower
from .rest import FrameBuffers, RestTracker

__all__ = ["ASK_AT", "FrameResult", "Monitor", "MonitorConfig", "Repetition",
           "SpringMonitor", "detector_weights", "frame_matches"]

#: where the rest pose comes from, where an event ends, what the classifier may do
REST_RULES = ("stillness", "start")
END_RULES = ("own", "settled")
CLASSIFIER_RULES = ("on", "evidence", "off")
#: the detector drops paths that can no longer reach this many times the largest ratio
#: the monitor acts on (its onset factors and abort factor): far above any of them
PRUNE_MARGIN = 2.0


@dataclass(frozen=True)
class MonitorConfig(Settings):
    """Thresholds of the monitor (every field is a config key of ``monitor``).

    Attributes
    ----------
    rest : {'stillness', 'start'}
        Where the person's rest pose comes from. 'stillness' (the default): only from
        `still_s` seconds held still (the stillness test below), at any time outside a
        repetition, renewed at each; until one is found the stream is compared relative
        to the templates' own rest pose (their mean), so a stream that starts
        mid-exercise, or never stands still, is compared as it comes. 'start': the first
        `calibration_s` seconds are taken as rest, whatever they hold (before_05's rule).
    calibration_s : float
        With ``rest: start``: seconds at the start of the stream taken as the rest pose.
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
    still_lag_s : float
        The stillness test's speeds are each joint's turn over this many seconds (at
        least one frame), not from one frame to the next: a frame-to-frame turn grows with
        the frame rate for the same jitter (at 120 fps on 31 bones of a motion capture the
        quietest quarter second of a session still had a joint at 78-149 deg/s frame to
        frame, 32-78 over 0.1 s), so one `still_deg_s` holds at 25 and at 120 fps.
    end : {'own', 'settled'}
        Where a repetition's event ends. 'own' (the default): at the repetition's own end
        (where the estimate entered the template's last segment plus that segment's
        length at the repetition's tempo), and matches that began after it are kept, so
        the next repetition (the other leg's raise, begun while this one settled) is
        followed from its start; a match must also take at least ``1 / max_length`` of
        the template frames it covers in stream frames. 'settled': at the frame the end
        was decided (`settle_s` later), no match reaching back before it (before_05's rule).
    classifier : {'on', 'evidence', 'off'}
        What the `ActionClassifier` (where the templates file has one) may do. 'on' (the
        default): the classifier alone names the action, wherever its most probable
        action differs from the followed template's; 'evidence': only where it names
        another action with probability at least `classifier_confidence` (otherwise every
        template's match may take over); 'off': never (the templates' matches alone
        decide). Measured where a classifier is fit (docs/own-recordings.md): on UI-PRMD's
        sessions F1 0.977 (on), 0.974 (evidence at 0.6), 0.971 (at 0.8), action accuracy
        0.73 without it; on CMU mocap with one session's classifier 17 of 17 repetitions
        and no false alarm (on), 15 and 1 (evidence at 0.8), 17 and 1 (off).
    classifier_confidence : float
        With ``classifier: evidence``, the probability at or above which the classifier
        overrides the template match.
    reject_factor : float
        A repetition whose whole-body cost (every channel weighted alike) is more than
        this many times its template's yardstick, the spread of the action's own
        executions in the template recordings (`wooedtw.live.open_set`), is not that
        action: it is no event (`Monitor.rejected` keeps it, `FrameResult.rejected` says
        so on the frame it ends); 0 rejects nothing, nor does a template without
        `Template.own_costs`. The default is measured in docs/open-set.md.
    detector : {'movement', 'weighted'}
        Joint weights of the detector: how far each joint moves in the template
        ('movement'), or that times the template's own (CMA-ES) weights ('weighted'), for
        data whose templates carry large non-functional motion (the synthetic squats' head
        and hands); on UI-PRMD 'movement' detects better (docs/live.md).
    type_cost : float
        Where an action's templates show execution types (correct, too fast, ...), a
        repetition gets the type of the template with the least ``|log(n / m)| +
        type_cost * log(c)``: n and m the repetition's and the template's frames (the
        tempo, which DTW is blind to), c the DTW cost of the repetition against it (the
        shape and amplitude); 0 names it by duration alone. The default is the one chosen on
        the physiotherapy sessions (docs/continuous.md).
    """

    section = "sessions.monitor"
    rest: str = "stillness"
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
    still_lag_s: float = 0.1
    detector: str = "movement"
    type_cost: float = 0.3
    end: str = "own"
    classifier: str = "on"
    classifier_confidence: float = 0.8
    reject_factor: float = 3.0

    def check(self) -> None:
        if not 0 < self.calibration_s <= 60:
            raise ValueError(f"calibration_s: must be in (0, 60] s, got {self.calibration_s}")
        for name in ("settle_s", "still_s", "stall_s"):
            if not 0 <= getattr(self, name) <= 10:
                raise ValueError(f"{name}: must be in [0, 10] s, got {getattr(self, name)}")
        if self.stall_s <= 0:
            raise ValueError(f"stall_s: must be > 0, got {self.stall_s}")
        if not 0 < self.end_progress <= 1:
            raise ValueError(f"end_progress: must be in (0, 1], got {self.end_progress}")
        if not 0 <= self.onset <= 1:
            raise ValueError(f"onset: must be in [0, 1], got {self.onset}")
        if not 0 < self.switch_ratio <= 1:
            raise ValueError(f"switch_ratio: must be in (0, 1], got {self.switch_ratio}")
        if self.detector not in ("movement", "weighted"):
            raise ValueError(f"detector: {self.detector!r} is not movement or weighted")
        if not 0 <= self.stall_share <= 1:
            raise ValueError(f"stall_share: must be in [0, 1], got {self.stall_share}")
        for name in ("onset_factor", "abort_factor"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        if not 1 < self.max_length <= 20:
            raise ValueError(f"max_length: must be in (1, 20] (times the template), got "
                             f"{self.max_length}")
        if self.still_deg_s <= 0:
            raise ValueError(f"still_deg_s: must be > 0, got {self.still_deg_s}")
        if not 0 <= self.type_cost <= 100:
            raise ValueError(f"type_cost: must be in [0, 100], got {self.type_cost}")
        for key, allowed in (("rest", REST_RULES), ("end", END_RULES),
                             ("classifier", CLASSIFIER_RULES)):
            if getattr(self, key) not in allowed:
                raise ValueError(f"{key}: {getattr(self, key)!r} is not one of "
                                 f"{', '.join(allowed)}")
        if not 0 <= self.still_lag_s <= 2:
            raise ValueError(f"still_lag_s: must be in [0, 2] s, got {self.still_lag_s}")
        if not 0 <= self.reject_factor <= 100:
            raise ValueError(f"reject_factor: must be in [0, 100] (0: off), got "
                             f"{self.reject_factor}")
        if not 0 <= self.classifier_confidence <= 1:
            raise ValueError(f"classifier_confidence: must be in [0, 1], got "
                             f"{self.classifier_confidence}")

    @classmethod
    def before_05(cls, **changes) -> MonitorConfig:
        """The monitor's rules before 0.5 (rest from the stream's start, events ending where
        the end was decided, frame-to-frame stillness), for the studies that reproduce
        earlier tables."""
        return cls(**{"rest": "start", "end": "settled", "still_lag_s": 0.0, **changes})


class Monitor:
    """Find, follow and tell apart repetitions of several motor actions in one stream.

    Parameters
    ----------
    templates : sequence of Template
        One per action (same joints and frame rate).
    config : MonitorConfig, optional
    classifier : ActionClassifier, optional
        Tells the actions apart (from detection on, and at the end of a repetition).
    assessors : mapping of action -> wooedtw.live.Assessor, optional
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
        self.config.validated()
        t0 = self.templates[0]
        for t in self.templates:
            if t.joint_names != t0.joint_names:
                raise ValueError(f"templates: {t.action!r} has other joints than "
                                 f"{t0.action!r}")
            if t.frame_rate != t0.frame_rate:
                raise ValueError(f"templates: {t.action!r} has another frame rate")
        cfg = self.config
        self.joint_names = t0.joint_names
        self.n_joints = len(self.joint_names)
        self.frame_rate = t0.frame_rate
        self.variants = variants_of(self.templates)
        kinds = {t.rest_relative for t in self.templates}
        if len(kinds) > 1:
            raise ValueError("templates: some compare rest-relative frames, some frames as "
                             "they come (rest_relative); one stream is one or the other")
        turners = [t for t in self.templates if t.turning is not None]
        settings = {t.turning for t in turners}
        if len(settings) > 1:
            raise ValueError(f"templates: turning settings differ ({sorted(settings)}); the "
                             "stream's turning is computed once for all templates")
        self.detector = Detector(self.variants, cfg.onset, cfg.onset_factor,
                                 cfg.detector == "weighted", cfg.stall_share,
                                 1.0 / cfg.max_length if cfg.end == "own" else 0.0,
                                 PRUNE_MARGIN * max(cfg.abort_factor, cfg.onset_factor,
                                                    *(t.onset_factor or 0.0
                                                      for t in self.templates)))
        n = int(cfg.max_length * max(v.n_frames for v in self.variants)) + int(
            cfg.calibration_s * self.frame_rate) + 8
        self.buffers = FrameBuffers(n, self.n_joints,
                                    turners[0].turning_stream() if turners else None)
        provisional = None
        if cfg.rest == "stillness":  # until the stream stands still: the templates' rest
            provisional = rest_pose(np.stack([t.rest for t in self.templates]))
        self.rest = RestTracker(self.n_joints, cfg.calibration_s * self.frame_rate,
                                int(round(cfg.still_s * self.frame_rate)), kinds == {True},
                                provisional)
        self.rest.seen = self.detector.seen  # the detector leaves out what rest did not see
        # the stillness test's lag in frames (at least one)
        self._lag = max(1, int(round(cfg.still_lag_s * self.frame_rate)))
        self.follower = Follower(self.variants, self.detector, self.buffers, self.frame_rate,
                                 cfg, None if cfg.classifier == "off" else classifier,
                                 self.assessors, self.rest.learns)
        chans = t0.channel_list()
        self.channels = chans
        for t in self.templates:
            if t.channel_list() != chans:
                raise ValueError(f"templates: {t.action!r} has other channels than "
                                 f"{t0.action!r}")
        self._motion = _kernels.largest_motion
        bind_kernel(self, "_intake", _kernels.take_frame, ("take_frame",))
        self._kinds, self._scales = motion_arrays(chans)
        self.reset()

    def spawn(self) -> Monitor:
        """A monitor of the same templates, configuration, classifier and assessors for
        another stream, in its initial state, sharing this one's read-only arrays (the
        templates, the detector's layout of them, every follower's reference): a process
        following many people at once keeps one copy of them in the caches (``wooedtw
        bench``'s many-streams rows) and builds each monitor without the templates'
        preparation. Its events are those of a monitor built anew."""
        shared = [self.templates, self.variants, self.classifier, self.assessors,
                  *self.templates, *self.variants, *self.detector.spring.constants(),
                  *self.detector.weights]
        for al in self.follower.aligners:
            shared += al.constants()
        twin = copy.deepcopy(self, {id(x): x for x in shared})
        twin.reset()
        return twin

    def reset(self) -> None:
        """Start a new stream (a new person or session): calibrate again."""
        self.n_frames = 0
        self.missing = 0
        self.incomplete = 0
        self.rest.reset()
        self.detector.reset()
        self.buffers.reset()
        self.follower.stop()
        self.events: list[Repetition] = []
        self.rejected: list[Repetition] = []  # followed, not its template's action

    # -- per frame ------------------------------------------------------------------------

    def push(self, frame) -> FrameResult:
        """Take the next stream frame (K, 4) and say what it is."""
        t = self.n_frames
        self.n_frames = t + 1
        f = np.ascontiguousarray(frame, dtype=np.float64)  # the intake kernel's type
        if f.shape != (self.n_joints, 4):
            return self._missing(t)
        rest = self.rest
        if not rest.calibrated:
            return self._calibrate(t, f)
        lag = max(1, min(self._lag, t))  # the stillness test's, in frames
        if rest.any_unset:  # a joint not measured before: the intake step by step
            got = self._intake_first_sight(t, f, lag)
            if got is None:
                return self._missing(t)
            unseen, motion = got
        else:
            # rest-relative frame, buffers and the stillness test's motion in one call;
            # joints not measured are held at their last good value, out of the cost
            buf = self.buffers
            unseen, motion = self._intake(rest.rest_conj, f, rest.relative_frame, rest.seen,
                                          buf.absolute, buf.relative, t, lag, self._kinds,
                                          self._scales, self.frame_rate)
            if unseen == self.n_joints:
                return self._missing(t)
            if buf.turning is not None:
                buf.put_turning(t, rest.relative_frame)
        lost = None
        if unseen:
            self.incomplete += 1
            lost = [self.joint_names[k] for k in np.flatnonzero(~rest.seen)]
        # stillness (how fast any joint turned over the last `still_lag_s`, as received,
        # held joints filled in) while idle and while following
        calm = motion <= self.config.still_deg_s
        if self.follower.active is None:
            if rest.learn(self.buffers.absolute[t % self.buffers.n], calm):
                self.detector.forget(t)  # the first rest found: no path spans the change
            chosen = self.detector.step(rest.relative_frame, t)
            res = self._detect(t, chosen)
        else:
            res = self._follow(t, calm, self.detector.step(rest.relative_frame, t))
        if lost:
            res.missing_joints = lost
        return res

    def _intake_first_sight(self, t: int, f: np.ndarray, lag: int
                            ) -> tuple[int, float] | None:
        """The intake of `push` while some joint has never been measured (it takes the
        first pose it is seen in as its rest before the frame is related): None if no
        joint is measured, else the joints not measured and the motion."""
        rest = self.rest
        unseen = rest.relate(f)
        if unseen == self.n_joints:
            return None
        buf = self.buffers
        if unseen:
            f = np.where(rest.seen[:, None], f, buf.absolute[(t - 1) % buf.n])
        rest.first_sight(f)
        motion = self._motion(buf.absolute[(t - lag) % buf.n], f, self._kinds, self._scales,
                              self.frame_rate / lag)
        buf.put(t, f, rest.relative_frame)
        return unseen, motion

    def _calibrate(self, t: int, f: np.ndarray) -> FrameResult:
        got = self.rest.calibrate(f)
        if got is None:
            return self._missing(t)
        ok, unit = got
        buf = self.buffers
        buf.absolute[t % buf.n] = np.where(ok[:, None], unit, buf.absolute[(t - 1) % buf.n])
        if self.rest.calibrated:
            self.detector.forget(t)  # no match reaches back into the calibration
        res = FrameResult(t, "calibrating")
        if not ok.all():
            self.incomplete += 1
            res.missing_joints = [self.joint_names[k] for k in np.flatnonzero(~ok)]
        return res

    def _missing(self, t: int) -> FrameResult:
        """A frame without any usable joint: hold the state and the buffers."""
        self.missing += 1
        self.buffers.hold(t)
        return FrameResult(t, "missing")

    def _detect(self, t: int, best: int) -> FrameResult:
        """Variant `best` (from the detector; -1 none) has a match below its threshold:
        follow it."""
        if best < 0:
            return FrameResult(t, "idle")
        s = self.detector.onset_start(best)
        first = max(self.detector.after + 1, s, t - self.buffers.n + 1)
        self.follower.begin(best, first, t, t, float(self.detector.spring.best_ratio[best]))
        return self.follower.result(t, self.follower.aligners[best].end)

    def _follow(self, t: int, calm: bool, chosen: int = -1) -> FrameResult:
        fol = self.follower
        det = self.detector
        tail = fol.tail
        if tail is not None and chosen >= 0:
            # the next repetition began after the best end of this one: end it there and
            # follow the next (repetitions back to back, without rest between them)
            ev = fol.end_at(tail[0], t)
            start = det.onset_start(chosen)
            fol.stop()
            self.rest.interrupt()
            det.drop_before(tail[0])
            first = max(tail[0] + 1, start, t - self.buffers.n + 1)
            fol.begin(chosen, first, t, t, float(det.spring.best_ratio[chosen]))
            return self._emit(fol.result(t, fol.aligners[chosen].end), ev)
        res = fol.step(t, calm)
        outcome = fol.outcome
        if outcome is not None:
            last = res.event.last if outcome == "ended" else None
            if outcome == "ended":
                self._emit(res, res.event)
            self._stop(t, last)
            if outcome == "stalled":  # a new stance, not a repetition: stand there now
                buf = self.buffers
                self.rest.rest_from(buf.absolute[np.arange(fol.still_since, t + 1) % buf.n])
        else:  # the next repetition's onset must start after this one's best end
            det.spring.onset_after = -1 if fol.tail is None else fol.tail[0]
        return res

    def finish(self) -> Repetition | None:
        """The stream has ended: the repetition in progress, if any, is reported (its
        event's `complete` False if it had not got near its template's end; None where it
        is rejected, which `rejected` keeps) and the monitor is idle."""
        fol = self.follower
        if fol.active is None or self.n_frames == 0:
            return None
        t = self.n_frames - 1
        v = fol.active
        j = fol.aligners[v].end
        ev = fol.end_at(t, t)
        ev.complete = bool(j >= self.config.end_progress * (self.variants[v].n_frames - 1))
        if not ev.complete:  # judged against the part of the template it got through
            fol.judge(ev, fol.judged, open_end=True)
        self._emit(None, ev)
        self._stop(t)
        return None if ev.rejected else ev

    def _emit(self, res: FrameResult | None, ev: Repetition) -> FrameResult | None:
        """A repetition has ended (on frame result `res`): an event, or, where it is not
        its template's action (`Repetition.rejected`), kept in `rejected` and said on
        the frame as `FrameResult.rejected`."""
        if ev.rejected:
            self.rejected.append(ev)
        else:
            self.events.append(ev)
        if res is not None:
            res.event, res.rejected = (None, ev) if ev.rejected else (ev, None)
        return res

    def _stop(self, t: int, last: int | None = None) -> None:
        """The follower stops at frame `t`; a repetition that ended at frame `last`
        (``end: own``) keeps the matches that began after it."""
        self.follower.stop()
        self.rest.interrupt()
        if last is not None and self.config.end == "own":
            self.detector.drop_before(last)  # the next repetition may have begun
        else:
            self.detector.forget(t)  # no path may reach back into this repetition

class SpringMonitor(Monitor):
    """The alternative of plain SPRING (Sakurai et al. 2007): a repetition is reported when
    a variant's complete match (the whole template, from a free start) has a relative cost
    below `onset_factor` and has not improved for `settle_s`; the action is the
    classifier's (or the best match's). It knows a repetition only once it is over, so it
    says 'idle' for every frame: the live labels are what following adds."""

    def push(self, frame) -> FrameResult:
        res = super().push(frame)
        if res.state in ("missing", "calibrating"):
            return res
        return FrameResult(res.frame, "idle", event=res.event, rejected=res.rejected)

    def reset(self) -> None:
        super().reset()
        self._cand = None  # (ratio, variant, start, end)

    def _detect(self, t: int, best: int = -1) -> FrameResult:
        # the lowest complete match among those below their template's threshold
        det = self.detector
        end_ratio, factor = det.spring.end_ratio, det.onset_factors
        v = int(np.argmin(np.where(end_ratio <= factor, end_ratio, np.inf)))
        ratio = end_ratio[v]
        if ratio <= factor[v] and (self._cand is None or ratio < self._cand[0]):
            self._cand = (ratio, v, max(det.complete_start(v), det.after + 1), t)
        if self._cand is None or t - self._cand[3] < self.config.settle_s * self.frame_rate:
            return FrameResult(t, "idle")
        ratio, v, first, last = self._cand
        self._cand = None
        v = self.follower.classified(first, last, v)
        var = self.variants[v]
        tmpl = var.template
        n = last - first + 1
        # the match's mean local cost, from its frames aligned offline (once per event)
        buf = self.buffers
        rel = buf.relative[np.arange(max(first, last - buf.n + 1), last + 1) % buf.n]
        a = align(rel, var.reference, var.weights, open_end=False)
        mean = a.cost / a.length
        ev = Repetition(tmpl.action, var.side, first, last, t, t, float(mean),
                        float(mean / tmpl.cost_scale), n / self.frame_rate, n / tmpl.n_frames,
                        {}, tmpl.reference_id, match_ratio=float(ratio),
                        execution=tmpl.execution)
        self.follower.judge(ev, v)
        self.detector.forget(last)
        return self._emit(FrameResult(t, "idle"), ev)
