"""The monitor's follower: one repetition from its detected start to its end.

From the detected start an `OnlineAligner` (the template's recursion and weights) replays
the buffered frames and then takes one frame per step; its estimate gives the reference
frame, segment and progress of every frame. While it follows:

- a variant whose match from about the same start fits clearly better (`switch_ratio`)
  takes over; with an `ActionClassifier`, the classifier alone changes the action: at
  once (its model for detection, `ActionClassifier.early`), half-way and at three
  quarters (by the estimate or the time followed, whichever comes first) and at the end;
- it halts before the template's peak while the person holds still (`stall_s`): a change
  of stance, not a repetition; the still pose becomes the rest (outcome ``stalled``);
- no variant matches any more (every ratio above `abort_factor`) or it lasts longer than
  `max_length` times the template: abandoned, no event (``abandoned``);
- the estimate has stayed in the template's last segment for `settle_s`, or is nearly
  through and the person holds still: the repetition ends (``ended``) with a
  `Repetition` whose first frame is read from the alignment (where it left the
  template's lead-in, less the lead-in's length) and whose last frame is its own end
  (``end: own``: where the estimate entered the last segment plus that segment's length
  at the repetition's tempo; with ``end: settled`` the frame the end was decided);
- with ``classifier: evidence`` the classifier changes the action only where its
  probability of the other action is at least `classifier_confidence`;
- once the estimate is nearly through (`end_progress`), the followed variant's complete
  match is watched (the **tail**): its best ratio and the frame it ended at. Where
  repetitions follow each other without rest, the monitor ends this one at that frame as
  soon as the next one is detected after it (`end_at`); where another movement follows,
  the repetition ends there once that match has not improved for `settle_s`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..dtw.alignment import align
from ..dtw.online import OnlineAligner
from .detector import Detector, Variant
from .events import FrameResult, Repetition, frame_matches
from .open_set import repetition_cost, yardstick
from .rest import FrameBuffers

#: shares of the template (by the estimate or the time followed) at which the classifier
#: is asked while following: at once (the detector's relative costs cannot see how the arms
#: are held), half-way and at three quarters
ASK_AT = (0.0, 0.5, 0.75)


class Follower:
    """Follows one repetition at a time (see the module docstring).

    Parameters
    ----------
    variants : sequence of Variant
    detector : Detector
        Read, not changed: its ratios decide switches and aborts.
    buffers : FrameBuffers
    frame_rate : float
    config : MonitorConfig
    classifier : ActionClassifier, optional
    assessors : mapping of action -> Assessor, optional
    stall : bool
        Drop a follower that halts before the template's peak (a change of stance, which
        moves a learnt rest pose); off where the monitor learns no rest, whose frames are
        compared as they come and where a hold mid-movement is part of an exercise.

    Attributes
    ----------
    active : int or None
        The variant followed.
    outcome : str or None
        How the last `step` ended the repetition: 'ended', 'abandoned', 'stalled'
        (then `still_since` is the first frame held still), or None.
    """

    def __init__(self, variants: Sequence[Variant], detector: Detector,
                 buffers: FrameBuffers, frame_rate: float, config, classifier=None,
                 assessors: Mapping | None = None, stall: bool = True):
        self.stalls = stall
        self.variants = list(variants)
        self.detector = detector
        self.buffers = buffers
        self.frame_rate = frame_rate
        self.config = config
        self.classifier = classifier
        self.assessors = dict(assessors or {})
        self.n_joints = self.variants[0].reference.shape[1]
        self.aligners = [OnlineAligner(v.follower_reference, v.follower_weights,
                                       path_weighting=v.template.path_weighting)
                         for v in self.variants]
        # per variant, as plain Python values: the per-frame code reads them every frame
        self._wide = [v.follower_reference.shape[1] > self.n_joints for v in self.variants]
        self._tmpl_of = [v.template for v in self.variants]
        self._seg_of = [v.template.segments.tolist() for v in self.variants]
        # with a classifier, the classifier alone changes the action: a variant of another
        # template never takes over (on UI-PRMD's sessions, where the detector cannot
        # tell squat from sit to stand, letting them took F1 0.974 to 0.921)
        self._rivals = [[u for u in range(len(self.variants)) if u != k and (
            classifier is None or self.variants[u].index == self.variants[k].index)]
            for k in range(len(self.variants))]
        self._type_cost = config.type_cost
        self._own_end = config.end == "own"
        # the probability at which the classifier may rename (0: whenever it disagrees)
        self._confidence = (config.classifier_confidence if config.classifier == "evidence"
                            else 0.0)
        # per variant, its template's yardstick of whole-body cost (NaN: rejects nothing)
        self._yardstick = [yardstick(v.template.own_costs) for v in self.variants]
        self._stall_n = config.stall_s * frame_rate
        self._settle_n = config.settle_s * frame_rate
        self.active = None
        self.outcome = None
        self.still_since = -1
        self.match_ratio = float("nan")
        self.judged = -1  # the variant of the last event
        self.tail = None
        self._tail_stale = 0

    def _frame_for(self, v: int, frame: np.ndarray) -> np.ndarray:
        """The follower's frame of variant `v`: pose and turning, or the pose alone."""
        return frame if self._wide[v] else frame[: self.n_joints]

    def begin(self, v: int, first: int, t: int, detected: int,
              ratio: float | None = None) -> None:
        """Follow variant `v` from stream frame `first`: replay the buffered frames.
        `ratio` is the detector's ratio of the match that started it (kept on a switch)."""
        self.active = v
        self.first = first
        self.detected = detected
        if ratio is not None:
            self.match_ratio = ratio
        self.tail = None  # (frame, ratio) of the best complete match once nearly through
        self._tail_stale = 0
        self._settled = 0
        self._calm = 0
        self._asked = 0  # how many of ASK_AT the classifier has been asked at
        self._replay(v, first, t)

    def _replay(self, v: int, first: int, t: int) -> OnlineAligner:
        """Variant `v`'s aligner, reset and fed the buffered frames first..t."""
        al = self.aligners[v]
        al.reset()
        n = self.buffers.n
        self.origin = max(first, t - n + 1)  # the alignment's stream frame 0
        frames = self.buffers.follower
        for i in range(self.origin, t + 1):
            al.push(self._frame_for(v, frames[i % n]))
        return al

    def stop(self) -> None:
        self.active = None

    def result(self, t: int, j: int) -> FrameResult:
        """The frame of the followed variant, matched to its reference frame `j`."""
        v = self.active
        tmpl = self._tmpl_of[v]
        return FrameResult(t, "active", tmpl.action, self.variants[v].side, j,
                           tmpl.segment_names[self._seg_of[v][j]],
                           j / max(tmpl.n_frames - 1, 1))

    def step(self, t: int, calm: bool) -> FrameResult:
        """Frame `t` (in the buffers) while following; sets `outcome`."""
        self.outcome = None
        v = self.active
        al = self.aligners[v]
        buf = self.buffers
        j = al.push(self._frame_for(v, buf.follower[t % buf.n]))
        cfg = self.config
        det = self.detector.spring
        # a variant that fits clearly better from (about) the same start takes over (no
        # match: cost inf); not in the tail, where the detector's ratios are of matches
        # that start after it (the next repetition's)
        if self._rivals[v] and self.tail is None and (
                det.lowest < cfg.switch_ratio * float(det.best_ratio[v])):
            # (no variant below that share of the followed one's ratio: none to try)
            cost = det.best_ratio.tolist()
            for u in self._rivals[v]:
                if cost[u] < cfg.switch_ratio * cost[v]:
                    self.begin(u, self.first, t, self.detected)
                    v, al = u, self.aligners[u]
                    j = al.end
                    break
        tmpl = self._tmpl_of[v]
        asked = self._asked
        if self.classifier is not None and asked < len(ASK_AT) and (
                max(j, t - self.first) >= ASK_AT[asked] * tmpl.n_frames):
            # at once, half-way and three quarters: the classifier may correct the action
            # (early on, a squat and a sit to stand look alike; by three quarters the peak
            # pose is in); by the estimate or by the time followed, whichever comes first
            u = self.classified(self.first, t, v, early=asked == 0)
            if u != v:
                self.begin(u, self.first, t, self.detected)
                v, al = u, self.aligners[u]
                j = al.end
                tmpl = self._tmpl_of[v]
            self._asked = asked + 1
        self._calm = self._calm + 1 if calm else 0
        if self.stalls and self._calm >= self._stall_n and j < self.detector.stall_frames[v]:
            # halted before the peak: a new stance, not a repetition
            self.outcome = "stalled"
            self.still_since = t - self._calm + 1
            return FrameResult(t, "idle")
        # abandon on the detector's view of this match (no backtrace per frame; in the tail
        # its ratios are of the next repetition's matches)
        if (self.tail is None and det.lowest > cfg.abort_factor) or (
                t - self.first > cfg.max_length * tmpl.n_frames):
            self.outcome = "abandoned"
            return FrameResult(t, "idle")
        res = self.result(t, j)
        if j >= cfg.end_progress * (tmpl.n_frames - 1):
            ratio = float(det.end_ratio[v])
            if self.tail is None or ratio < self.tail[1]:
                self.tail = (t, ratio)
                self._tail_ends = det.end_ratio.copy()  # every variant's, at that frame
                self._tail_stale = 0
            else:
                self._tail_stale += 1
            if self._tail_stale >= self._settle_n and np.isfinite(self.tail[1]):
                # the complete match has stopped improving: another movement follows
                res.event = self.end_at(self.tail[0], t)
                self.outcome = "ended"
                return res
        seg = self._seg_of[v]
        self._settled = self._settled + 1 if seg[j] == seg[-1] else 0
        # back at rest: settled in the last segment, or nearly through and held still (an
        # estimate that lags on the way back may never reach the last segment)
        need = self._settle_n
        if self._settled >= need or (self._calm >= need and j >= cfg.end_progress * (
                tmpl.n_frames - 1)):
            # the repetition's own end, not the frame the end was decided, so the next
            # repetition, begun meanwhile, is not swallowed: where the estimate entered the
            # last segment, plus that segment's length at the repetition's tempo
            last = self._own_last(v, t) if self._own_end else t
            res.event = self.end_at(last, t) if last < t else self.event(t, al.alignment())
            self.outcome = "ended"
        return res

    def _own_last(self, v: int, t: int) -> int:
        """The last frame of a repetition whose estimate has been in the template's last
        segment since frame ``t - settled + 1``: that frame plus the last segment's
        frames at the tempo so far (never after `t`)."""
        seg = self._seg_of[v]
        m = len(seg)
        n_last = int(np.sum(np.asarray(seg) == seg[-1]))
        entered = t - self._settled + 1 if self._settled else t
        if m - n_last <= 0:
            return t
        tempo = max(entered - self.first, 1) / (m - n_last)
        return int(min(t, entered + round(n_last * tempo) - 1))

    def end_at(self, last: int, t: int) -> Repetition:
        """The repetition followed ends at stream frame `last` (<= `t`, the frame now):
        its event, from the alignment of its frames up to `last`."""
        v = self.active
        a = (self.aligners[v] if last == t else self._replay(v, self.first, last)).alignment()
        ev = self.event(last, a)
        ev.reported = t
        return ev

    def execution_of(self, v: int, first: int, last: int) -> str:
        """The execution type of a repetition first..last followed with variant `v`: of
        the variants of its action (and side) that show a type, the one with the least
        ``|log(n / m)| + type_cost * log(c)``, n and m the repetition's and template's
        frames and c the DTW cost of the repetition against the template. DTW is blind
        to tempo by design, so its cost alone cannot tell a too-fast execution from a
        correct one; the duration alone cannot tell a low-amplitude one."""
        var = self.variants[v]
        kin = [u for u, x in enumerate(self.variants) if x.template.action == var.template.action
               and x.side == var.side and x.template.execution]
        if not kin:
            return var.template.execution
        n = last - first + 1
        frames = self.buffers.relative[np.arange(max(first, last - self.buffers.n + 1),
                                                 last + 1) % self.buffers.n]
        best, kind = np.inf, var.template.execution
        for u in kin:
            x = self.variants[u]
            score = abs(np.log(n / x.n_frames))
            if self._type_cost:
                c = align(frames, x.reference, x.weights, open_end=False).normalized_cost
                score += self._type_cost * np.log(max(c, 1e-9))
            if score < best:
                best, kind = score, x.template.execution
        return kind

    def classified(self, first: int, t: int, current: int, early: bool = False) -> int:
        """The variant to follow after asking the classifier about frames first..t:
        `current`, or the best variant of the action it names where it names another
        with at least the confidence required (no classifier: `current`)."""
        return self._ask(first, t, current, early)[0]

    def _ask(self, first: int, t: int, current: int, early: bool = False
             ) -> tuple[int, bool]:
        """`classified`, and whether the classifier decided (named an action with the
        confidence required, the current one or another)."""
        clf = self.classifier
        if clf is None:
            return current, False
        frames = self.buffers.recent(first, t)
        model = clf.early if early and clf.early is not None else clf
        p = model.probabilities(frames)
        action = max(p, key=p.get)
        if p[action] < self._confidence:
            return current, False
        return self.variant_of(action, current), True

    def variant_of(self, action: str, current: int) -> int:
        """The variant of `action` that fits best now (the current one if it is one)."""
        if self._tmpl_of[current].action == action:
            return current
        mine = [u for u, t in enumerate(self._tmpl_of) if t.action == action]
        ratio = self.detector.spring.best_ratio
        return min(mine, key=lambda u: ratio[u])

    def event(self, t: int, a) -> Repetition:
        """The `Repetition` ending at frame `t`, from alignment `a` of the followed
        variant."""
        v = self.active
        # the alignment shows where the movement left the template's lead-in: stream frames
        # before that beyond the lead-in's own length were idle (a start found early); the
        # event, its action, cost, segments and verdict are of the frames from there on
        first = self._trimmed(v, a)
        best = v
        end_ratio = self.detector.spring.end_ratio
        if self._own_end and self.tail is not None:
            end_ratio = self._tail_ends  # the complete matches where this one's best ended
        decided = False
        if self.classifier is not None:  # the whole movement is in now: the classifier
            best, decided = self._ask(first, t, v)
        if not decided and np.isfinite(end_ratio).any():  # or the best complete match
            u = int(np.argmin(end_ratio))
            best = u if end_ratio[u] < end_ratio[v] else v
        if best != v:
            v = best
            a = self._replay(v, first, t).alignment()
            first = self._trimmed(v, a)
        path = a.path[a.path[:, 0] >= first - self.origin]
        mean = a.cost / max(a.length, 1) if first == self.origin else self._mean_cost(v, path)
        side, tmpl = self.variants[v].side, self._tmpl_of[v]
        seg = np.asarray(tmpl.segments)
        labels = seg[path[:, 1]]
        spent = {}
        for k, name in enumerate(tmpl.segment_names):
            frames = np.unique(path[labels == k, 0]).size
            spent[name] = {"input": int(frames), "reference": int(np.sum(seg == k))}
        n = t - first + 1
        ev = Repetition(tmpl.action, side, first, t, self.detected, t, float(mean),
                        float(mean / tmpl.cost_scale), n / self.frame_rate,
                        n / tmpl.n_frames, spent, tmpl.reference_id,
                        frame_matches(path).tolist(), match_ratio=float(self.match_ratio),
                        execution=self.execution_of(v, first, t))
        self.judge(ev, v)
        self.judged = v  # the variant the event is of (judged again by `Monitor.finish`)
        if tmpl.action in self.assessors:  # the frames as received, not rest-relative
            ev.verdict = self.assessors[tmpl.action].assess(
                self.buffers.recent(first, t)).as_dict()
        return ev

    def judge(self, ev: Repetition, v: int, open_end: bool = False) -> None:
        """Set `ev`'s body ratio and whether it is rejected (`wooedtw.live.open_set`): its
        frames as received, relative to its own first frames, against variant `v` (with
        `open_end`, against the template's best prefix: a repetition cut short)."""
        scale = self._yardstick[v]
        if not scale > 0:  # NaN (no own costs) or an own cost of 0: nothing to judge by
            return
        cost = repetition_cost(self._tmpl_of[v], self.buffers.recent(ev.first, ev.last),
                               self.variants[v].reference, int(self.detector.lead_in[v]),
                               open_end)
        ev.body_ratio = cost / scale
        factor = self.config.reject_factor
        ev.rejected = bool(factor > 0 and ev.body_ratio > factor)

    def _mean_cost(self, v: int, path: np.ndarray) -> float:
        """Mean local cost of the follower of variant `v` over alignment cells `path`
        (stream frames counted from the replay's first)."""
        ref, w = self.variants[v].follower_reference, self.variants[v].follower_weights
        n = self.buffers.n
        frames = self.buffers.follower[(self.origin + path[:, 0]) % n][:, : ref.shape[1]]
        dots = np.abs(np.einsum("pkc,pkc->pk", frames, ref[path[:, 1]]))
        return float(np.mean((1.0 - dots) @ w))

    def _trimmed(self, v: int, a) -> int:
        """The stream frame where the movement began by alignment `a` of variant `v` (from
        the replay's first frame): where the path left the lead-in, less its length."""
        lead_in = self.detector.lead_in
        lead = int(np.argmax(a.path[:, 1] >= lead_in[v]))
        return self.origin + max(0, int(a.path[lead, 0]) - int(lead_in[v]))
