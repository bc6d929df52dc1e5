"""`RepetitionCounter`: count repetitions that follow each other back to back, live.

The `Monitor` finds a repetition as a departure from rest and back; a person doing
squats, push-ups or jumping jacks without a pause between them never returns to a rest
the monitor could measure, and its yardstick (the cost of standing still) means nothing
there. The counter instead reads the stream as a chain: repetition after repetition of
the templates of one action, with a "something else" state (the filler) before, between
and after them. One left-to-right dynamic-programming pass over every template frame
(`wooedtw.live._cycle`) keeps, for every state, the cheapest way the stream so far could
have reached it; each frame moves every path by exactly one step, so paths compare by
their summed cost without normalising.

- A template frame is held or advanced by 1 to `CounterConfig.max_tempo` frames per
  stream frame (a repetition from as slow as the stream lets it to `max_tempo` times
  faster than the template).
- The first frame of a template is entered from the filler or from the last frame of any
  template of the same action (the next repetition at once); leaving a last frame counts
  one repetition.
- The filler costs `CounterConfig.filler` times the templates' **motion energy** per frame
  (their frames' mean cost against their own mean pose): what a stream costs that holds
  any pose of the movement without moving through it. A repetition is counted only
  where following the template is cheaper than that.

Counts and intervals are those of the cheapest path and may be revised as the stream goes
on (a repetition is only sure once the next has begun); `finish` gives the final ones.
Several actions' templates run side by side, each action its own chain; the action is the
one whose chain fits best against its own filler.

The cheapest path is not yet evidence: a warm-up, a walk into view or another exercise
still finds a repetition or two cheaper than the filler. A repetition on it counts only
where it moved like the template (`CounterConfig.min_travel` to `max_travel` times the
way the templates move, every landmark unweighted: a body moving far more than the
template's is doing something else), lasted at most `max_length` times its template, and
fitted it (at most `max_cost` times the templates' motion energy per frame; 1 is how well
their own mean pose fits them); an action's count starts only once `min_repeats` such
repetitions are on its path. Where the best-fitting chain holds none, the result's action
is ``"none"`` (`NO_ACTION`), counted 0. Every threshold is in units of the templates' own
material (their motion energy, their way, their length), the same for every stream.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..data.rotations import fill_missing
from ..dtw.alignment import align
from ..settings import Settings
from . import _cycle
from .template import Template

WEIGHT_RULES = ("movement", "template", "uniform")
#: the action of a stream whose best-fitting chain holds no counted repetition
NO_ACTION = "none"


@dataclass(frozen=True)
class CounterConfig(Settings):
    """Settings of the repetition counter (the config section ``counter``).

    Attributes
    ----------
    filler : float
        Cost per frame of "no repetition", in units of the templates' motion energy (the
        mean cost of their frames against their own mean pose). Lower counts fewer
        repetitions, higher forces more (measured on RepCount-A, docs/camera-pose.md).
    max_tempo : int
        Template frames a stream frame may advance: a repetition may be up to this many
        times faster than its template (any slower one is followed).
    end_share : float
        At the end of the stream, a repetition in progress counts if it has passed this
        share of its template, and has lasted at most `max_slow` times the template (a
        pose of the movement held still, then hurried through at the end, is none).
    max_slow : float
        See `end_share`.
    min_travel : float
        A repetition counts only where the stream moved over it at least this share of the
        way the action's templates move (summed frame-to-frame distances): holding a pose
        of the movement is no repetition, however cheap.
    weights : {'movement', 'template', 'uniform'}
        Channel weights: 'movement' (the default) each channel's largest departure in the
        template from the template's mean pose, scaled to mean 1 with a floor of 2 % of
        the largest (channels that carry the repetition count, not those that jitter);
        'template' the templates' own weights; 'uniform' all 1.
    max_cost : float
        A repetition counts only where its mean cost per frame is at most this many times
        its action's motion energy (1: no worse than the templates' mean pose fits the
        templates); 0: no limit.
    max_travel : float
        A repetition counts only where the stream moved over it at most this many times
        the way its action's templates move (every landmark, unweighted); 0: no limit.
    min_repeats : int
        An action's count starts only once this many repetitions count on its path (then
        all of them count); 1: from the first.
    max_length : float
        A repetition counts only where it lasted at most this many times its template
        (a chain that crawls through the template is following something else); 0: no
        limit.
    negatives : float
        Where other actions' templates are loaded: a repetition counts only where its
        mean cost per frame is at most this share of the least cost (per DTW step) at
        which another action's template fits its template (a movement that another
        action's template would match as well is no evidence); 0: off.
    """

    section = "counter"
    filler: float = 2.5
    max_tempo: int = 3
    end_share: float = 0.8
    max_slow: float = 3.0
    min_travel: float = 0.3
    weights: str = "movement"
    max_cost: float = 2.0
    max_travel: float = 2.5
    min_repeats: int = 2
    max_length: float = 4.0
    negatives: float = 0.0

    def without_rejection(self) -> CounterConfig:
        """These settings with every repetition of the best path counted that moved
        `min_travel` (no `max_cost`, `max_travel`, `min_repeats`)."""
        return replace(self, max_cost=0.0, max_travel=0.0, min_repeats=1, max_length=0.0,
                       negatives=0.0)

    def check(self) -> None:
        if not 0 < self.filler <= 1000:
            raise ValueError(f"filler: must be in (0, 1000], got {self.filler}")
        if not 1 <= self.max_tempo <= 16:
            raise ValueError(f"max_tempo: a whole number from 1 to 16, got {self.max_tempo}")
        if not 0 <= self.end_share <= 1:
            raise ValueError(f"end_share: must be in [0, 1], got {self.end_share}")
        if not 1 <= self.max_slow <= 100:
            raise ValueError(f"max_slow: must be in [1, 100], got {self.max_slow}")
        if not 0 <= self.min_travel <= 10:
            raise ValueError(f"min_travel: must be in [0, 10], got {self.min_travel}")
        if self.weights not in WEIGHT_RULES:
            raise ValueError(f"weights: one of {', '.join(WEIGHT_RULES)}, got "
                             f"{self.weights!r}")
        if not 0 <= self.max_cost <= 1000:
            raise ValueError(f"max_cost: must be in [0, 1000] (0: no limit), got "
                             f"{self.max_cost}")
        if not (self.max_travel == 0 or self.min_travel <= self.max_travel <= 1000):
            raise ValueError(f"max_travel: 0 (no limit) or from min_travel "
                             f"({self.min_travel}) to 1000, got {self.max_travel}")
        if not (self.max_length == 0 or 1 <= self.max_length <= 100):
            raise ValueError(f"max_length: 0 (no limit) or in [1, 100], got {self.max_length}")
        if not 0 <= self.negatives <= 100:
            raise ValueError(f"negatives: must be in [0, 100] (0: off), got {self.negatives}")
        if not 1 <= self.min_repeats <= 100:
            raise ValueError(f"min_repeats: a whole number from 1 to 100, got "
                             f"{self.min_repeats}")


@dataclass(frozen=True)
class CountUpdate:
    """What the counter says after one frame.

    Attributes
    ----------
    t : int
        Frame index (0 = the first pushed).
    action : str
        The action that fits best so far.
    count : int
        Repetitions of `action` completed on its best path so far (may be revised), before
        the `CounterConfig.min_travel` test `result` and `finish` apply.
    phase : float or None
        Progress through the repetition under way on that path (0 first template frame,
        1 last), None between repetitions (the filler).
    missing : bool
        The frame had no usable channel (it changed no cost).
    """

    t: int
    action: str
    count: int
    phase: float | None
    missing: bool


@dataclass(frozen=True)
class CountResult:
    """The counts at the end of a stream.

    Attributes
    ----------
    action : str
        The action whose chain fits best (`scores` lowest); `NO_ACTION` where that
        chain holds no counted repetition.
    counts : dict of str -> int
        Per action, the repetitions counted on its best path.
    intervals : dict of str -> list of (int, int)
        Per action, each counted repetition's first and last frame (inclusive, 0 = the
        first pushed frame).
    scores : dict of str -> float
        Per action, the cost of its best path over what the filler alone would cost
        (1: nothing fits better than "no repetition"; lower fits better).
    n_frames : int
    """

    action: str
    counts: dict
    intervals: dict
    scores: dict
    n_frames: int = field(default=0)

    @property
    def count(self) -> int:
        """The count of `action` (0 for `NO_ACTION`)."""
        return self.counts.get(self.action, 0)


def movement_weights(ref: np.ndarray) -> np.ndarray:
    """Per channel of frames (m, K, 4) its largest cost against the frames' mean pose,
    scaled to mean 1, none under 2 % of the largest (`CounterConfig.weights`)."""
    dev = _departure(ref)
    w = dev.max(axis=0)
    if not w.max() > 0:
        return np.ones(ref.shape[1])
    w = np.maximum(w, 0.02 * w.max())
    return w / w.mean()


def _departure(ref: np.ndarray) -> np.ndarray:
    """Cost (m, K) of each frame's channels against the frames' mean pose."""
    mean = ref.mean(axis=0)
    mean /= np.maximum(np.linalg.norm(mean, axis=-1, keepdims=True), 1e-12)
    return 1.0 - np.abs(np.einsum("mkc,kc->mk", ref, mean))


def travel(frames: np.ndarray) -> float:
    """How far frames (m, K, 4) move: the summed chordal distances of consecutive frames
    (square root of their summed local costs), as the counter measures a stream."""
    dots = np.abs(np.einsum("mkc,mkc->mk", frames[1:], frames[:-1]))
    return float(np.sqrt(np.maximum(1.0 - dots, 0.0).sum(axis=1)).sum())


def motion_energy(ref: np.ndarray, weights: np.ndarray) -> float:
    """Mean weighted cost of frames (m, K, 4) against their own mean pose."""
    return float((_departure(ref) * weights).sum(axis=1).mean())


class RepetitionCounter:
    """Count the repetitions of one or several actions in a stream, frame by frame.

    Parameters
    ----------
    templates : sequence of Template
        One or more per action (all of the same channels); a template with ``mirror``
        also counts its mirrored execution. Frames are compared as the templates are
        (`Template.compared`; landmark and other vector channels as they are).
    config : CounterConfig, optional

    Examples
    --------
    >>> counter = RepetitionCounter(templates)          # doctest: +SKIP
    >>> for frame in stream:                            # doctest: +SKIP
    ...     update = counter.push(frame)                # (K, 4), NaN where missing
    >>> result = counter.finish()                       # doctest: +SKIP
    >>> result.action, result.count, result.intervals[result.action]  # doctest: +SKIP
    """

    def __init__(self, templates: Sequence[Template], config: CounterConfig | None = None):
        self._cycle = _cycle
        self.config = cfg = config or CounterConfig()
        templates = list(templates)
        if not templates:
            raise ValueError("templates: none given")
        joints = templates[0].joint_names
        for t in templates[1:]:
            if t.joint_names != joints:
                raise ValueError(f"templates: {t.action!r} has other channels than "
                                 f"{templates[0].action!r}")
        self.actions = tuple(dict.fromkeys(t.action for t in templates))
        self.templates = templates
        refs, wts, lengths, groups, energy, path = [], [], [], [], [], []
        for t in templates:
            for _, ref, _rest, w in t.variants():
                if cfg.weights == "movement":
                    w = movement_weights(ref)
                elif cfg.weights == "uniform":
                    w = np.ones(len(joints))
                else:
                    w = np.asarray(w, dtype=np.float64) / np.mean(w)
                refs.append(ref)
                wts.append(np.tile(w, (len(ref), 1)))
                lengths.append(len(ref))
                groups.append(self.actions.index(t.action))
                energy.append(motion_energy(ref, w))
                path.append(travel(ref))
        self.negative_cost = self._negatives(refs, wts, groups)
        self._rest = templates[0].rest
        self._relative = templates[0].rest_relative
        self.lengths = np.array(lengths, dtype=np.int64)
        self.travel = np.array(path)
        self.group_of = np.array(groups, dtype=np.int64)
        n_groups = len(self.actions)
        # the filler of an action: its templates' typical motion energy
        of = np.array(groups)
        self.energy = np.array([np.median(np.array(energy)[of == k]) for k in range(n_groups)])
        self.energy = np.maximum(self.energy, 1e-6)
        self.fill = cfg.filler * self.energy
        self.group_travel = np.array([np.median(np.array(path)[of == k])
                                      for k in range(n_groups)])
        self.refs = np.ascontiguousarray(np.concatenate(refs).transpose(1, 2, 0))
        self.wts = np.ascontiguousarray(np.concatenate(wts).T)
        self.wsum = self.wts.sum(axis=0)
        self.tmpl_of = np.repeat(np.arange(len(lengths)), lengths).astype(np.int64)
        self.j_of = np.concatenate([np.arange(m) for m in lengths]).astype(np.int64)
        ends = np.cumsum(lengths)
        self.first_of = (ends - self.lengths).astype(np.int64)
        self.last_of = (ends - 1).astype(np.int64)
        n_st = int(ends[-1])
        self._k = len(joints)
        self.d = np.full(n_st, np.inf)
        self.cnt = np.zeros(n_st, np.int64)
        self.st = np.zeros(n_st, np.int64)
        self.nd = np.full(n_st, -1, np.int64)
        self.sc = np.zeros(n_st)
        self.fd = np.zeros(n_groups)
        self.fcnt = np.zeros(n_groups, np.int64)
        self.fnd = np.full(n_groups, -1, np.int64)
        self._scratch = (np.zeros(n_st), np.zeros(n_st), np.zeros(n_st, np.int64),
                         np.zeros(n_st, np.int64), np.zeros(n_st, np.int64), np.zeros(n_st),
                         np.zeros(n_groups, np.int64), np.zeros(n_groups),
                         np.zeros(n_groups, np.int64))
        # per node (a completed repetition): end, start, parent, template, summed cost
        self._nodes = [np.zeros(1024, np.int64) for _ in range(4)] + [np.zeros(1024)]
        self._seen = np.zeros(self._k, dtype=np.bool_)
        self._prev = np.zeros((self._k, 4))
        self._moved = np.zeros(1)
        self._best = (np.zeros(n_groups, np.int64), np.zeros(n_groups),
                      np.zeros(n_groups, np.int64))
        self.reset()

    def _negatives(self, refs, wts, groups) -> np.ndarray:
        """Per template the least DTW cost per step at which another action's template
        fits it, under its weights (inf where no other action is loaded or
        `CounterConfig.negatives` is off)."""
        out = np.full(len(refs), np.inf)
        if not self.config.negatives:
            return out
        for k, (ref, w) in enumerate(zip(refs, wts, strict=True)):
            for i, other in enumerate(refs):
                if groups[i] != groups[k]:
                    a = align(other, ref, w[0], open_end=False)
                    out[k] = min(out[k], a.cost / a.length)
        return out

    def reset(self) -> None:
        """Start a new stream (the states themselves start at its first frame)."""
        self.n_nodes = 0
        self.t = 0
        self.n_seen = 0
        self._prev[:] = 0.0
        self._path = 0.0
        #: how far the stream has moved up to each frame (`_cycle.count_step`)
        self.travelled = []

    def _grow(self) -> None:
        if self.n_nodes + len(self.actions) + 2 <= len(self._nodes[0]):
            return
        grown = []
        for a in self._nodes:
            b = np.zeros(2 * len(a), a.dtype)
            b[:len(a)] = a
            grown.append(b)
        self._nodes = grown

    def push(self, frame: np.ndarray) -> CountUpdate:
        """Take one frame (K, 4) of the templates' channels (a NaN or zero-length channel
        is missing); return what the counter says now."""
        f = np.asarray(frame, dtype=np.float64)
        if f.shape != (self._k, 4):
            raise ValueError(f"frame: expected shape ({self._k}, 4), got {f.shape}")
        if self._relative:
            f = self.templates[0].compared(self._rest, f)
        self._grow()
        seen = self._seen
        ne, ns, npar, ntm, ncost = self._nodes
        self.n_nodes = self._cycle.count_step(
            f, seen, self._prev, self._moved, self.t, self.refs, self.wts, self.wsum, self.tmpl_of,
            self.j_of, self.first_of, self.last_of, self.group_of, self.fill,
            self.config.max_tempo, self.d, self.cnt, self.st, self.nd, self.sc, self.fd,
            self.fcnt, self.fnd, ne, ns, npar, ncost, ntm, self.n_nodes, *self._scratch)
        missing = not seen.any()
        self._path += self._moved[0]
        self.travelled.append(self._path)
        self.t += 1
        self.n_seen += not missing
        state, cost, count = self._best
        self._cycle.groups_best(self.d, self.cnt, self.fd, self.fcnt, self.tmpl_of,
                                self.group_of, state, cost, count)
        g = int(np.argmin(cost / self.fill))
        s = int(state[g])
        phase = None if s < 0 else float(self.j_of[s] / max(1, self.lengths[self.tmpl_of[s]]
                                                           - 1))
        return CountUpdate(self.t - 1, self.actions[g], int(count[g]), phase, missing)

    def result(self, action: str) -> tuple[int, list[tuple[int, int]], float]:
        """(count, intervals, score) of `action`'s best path so far, a repetition in
        progress counted once past `CounterConfig.end_share` of its template; only the
        repetitions that count (`_counted`)."""
        if self.t == 0:
            return 0, [], 1.0
        g = self.actions.index(action)
        best, node, extra = self.fd[g], self.fnd[g], None
        for k in np.flatnonzero(self.group_of == g):
            lo = self.first_of[k] + int(self.config.end_share * (self.lengths[k] - 1))
            longest = self.config.max_slow * self.lengths[k]
            for s in range(lo, self.last_of[k] + 1):
                if self.d[s] < best and self.t - self.st[s] <= longest:
                    best, node = self.d[s], self.nd[s]
                    extra = (int(self.st[s]), self.t - 1, float(self.d[s] - self.sc[s]), k)
        reps = self._counted(self._path_of(node) + ([extra] if extra else []), g)
        return len(reps), reps, float(best / (self.fill[g] * max(1, self.n_seen)))

    def completed(self, action: str) -> list[tuple[int, int]]:
        """The repetitions completed on `action`'s best path now (the one `push`'s count
        is of), each as `result` keeps them (first and last frame)."""
        g = self.actions.index(action)
        if self.t == 0:
            return []
        s = int(self._best[0][g])
        return self._counted(self._path_of(self.fnd[g] if s < 0 else self.nd[s]), g)

    def _path_of(self, node: int) -> list[tuple[int, int, float, int]]:
        """The repetitions (first frame, last frame, summed cost, template) of the path
        ending at `node`, first to last."""
        ne, ns, npar, tmpl, cost = self._nodes
        reps = []
        while node >= 0:
            reps.append((int(ns[node]), int(ne[node]), float(cost[node]), int(tmpl[node])))
            node = npar[node]
        return reps[::-1]

    def _counted(self, reps: list[tuple[int, int, float, int]], g: int
                 ) -> list[tuple[int, int]]:
        """The repetitions of a path that count for group `g` (`_evidence`), none until
        `CounterConfig.min_repeats` do."""
        kept = [(s, e) for s, e, c, k in reps if self._evidence(s, e, c, k, g)]
        return kept if len(kept) >= self.config.min_repeats else []

    def _evidence(self, s: int, e: int, cost: float, k: int, g: int) -> bool:
        """Whether the repetition from frame s to e, of summed cost `cost` against
        template `k`, moved like the templates (`CounterConfig.min_travel`,
        `max_travel`: a pose of the movement held still and a hurried end is none, nor a
        body moving far more than the templates) and fitted them
        (`CounterConfig.max_cost`, `negatives`)."""
        cfg = self.config
        start = self.travelled[s] if s < len(self.travelled) else self._path
        moved = self.travelled[min(e, len(self.travelled) - 1)] - start
        way = self.group_travel[g]
        if moved < cfg.min_travel * way or 0 < cfg.max_travel * way < moved:
            return False
        per_frame = cost / (e - s + 1)
        if 0 < cfg.max_length * self.lengths[k] < e - s + 1:
            return False
        if cfg.negatives and per_frame > cfg.negatives * self.negative_cost[k]:
            return False
        return not cfg.max_cost or per_frame <= cfg.max_cost * self.energy[g]

    def finish(self) -> CountResult:
        """The counts, intervals and scores at the end of the stream."""
        counts, intervals, scores = {}, {}, {}
        for a in self.actions:
            counts[a], intervals[a], scores[a] = self.result(a)
        action = min(self.actions, key=scores.get)
        if not counts[action]:  # the chain that fits best holds no evidence
            action = NO_ACTION
        return CountResult(action, counts, intervals, scores, self.t)


def cycle_template(frames: np.ndarray, action: str, channels: Sequence,
                   frame_rate: float, reference_id: str = "",
                   rest_relative: bool = False) -> Template:
    """A counter's template from one repetition's frames (m, K, 4) of vector channels
    (landmarks, inertial triads): missing frames filled from their neighbours, one
    segment, uniform weights (the counter weighs by `CounterConfig.weights`)."""
    f, _ = fill_missing(np.asarray(frames, dtype=np.float64), 10**6)
    names = tuple(c.name for c in channels)
    if not np.isfinite(f).all() or len(f) < 2:
        raise ValueError(f"template {reference_id or action!r}: fewer than two frames with "
                         "the channels measured")
    return Template(action, f, np.zeros(len(f), dtype=np.int64), ("repetition",), names,
                    np.ones(len(names)), float(frame_rate), reference_id,
                    rest_relative=rest_relative, channels=tuple(channels))


@dataclass(frozen=True)
class _Line:
    """One output line of `CountingMonitor` (`as_dict`), with the repetition it counted."""

    fields: dict
    event: _Line | None = None

    def as_dict(self) -> dict:
        return dict(self.fields)


class CountingMonitor:
    """`RepetitionCounter` behind the interface of the stream runner (``wooedtw monitor
    --count``): per frame a line ``{"t", "action", "count", "phase", "missing"}`` (the
    completed repetitions of the best path as `finish` counts them; action `NO_ACTION`
    while none counts), a line
    ``{"event": "repetition", "action", "count", "start", "end"}`` each time the best
    path's count rises, and at the end of input ``{"event": "counts", ...}`` with every
    action's count, intervals and score (`CountResult`)."""

    def __init__(self, templates: Sequence[Template], config: CounterConfig | None = None):
        self.templates = list(templates)
        self.config = config
        self.joint_names = self.templates[0].joint_names
        self.n_joints = len(self.joint_names)
        self.channels = self.templates[0].channel_list()
        self.counter = RepetitionCounter(self.templates, self.config)
        self.reset()

    def reset(self) -> None:
        self.counter.reset()
        self._shown = self._path = (None, 0)
        self._done = []

    def push(self, frame: np.ndarray) -> _Line:
        u = self.counter.push(frame)
        if (u.action, u.count) != self._path:  # its completed repetitions, as kept at the
            self._path = (u.action, u.count)   # end (`RepetitionCounter.completed`)
            self._done = self.counter.completed(u.action)
        count = len(self._done)
        line = {"t": u.t, "action": u.action if count else NO_ACTION, "count": count,
                "phase": None if u.phase is None else round(u.phase, 4),
                "missing": u.missing}
        event = None
        if count > 0 and (u.action != self._shown[0] or count > self._shown[1]):
            event = _Line({"event": "repetition", "action": u.action, "count": count,
                           "start": self._done[-1][0], "end": self._done[-1][1]})
        self._shown = (u.action, count)
        return _Line(line, event)

    def finish(self) -> _Line:
        r = self.counter.finish()
        return _Line({"event": "counts", "action": r.action, "count": r.count,
                      "counts": r.counts,
                      "intervals": {a: [list(x) for x in v] for a, v in r.intervals.items()},
                      "scores": {a: round(s, 4) for a, s in r.scores.items()},
                      "frames": r.n_frames})


def period_template(frames: np.ndarray, action: str, channels: Sequence, frame_rate: float,
                    shortest: int, longest: int, reference_id: str = "") -> Template | None:
    """A template cut from the stream itself, no repetition marked: the period of frames
    (T, K, 4) by their autocorrelation between `shortest` and `longest` frames (the lag of
    its highest value there), and of the first three periods' starts the one whose period
    best matches the next (least DTW cost per path step). None where the frames hold
    fewer than two such periods."""
    f, _ = fill_missing(np.asarray(frames, dtype=np.float64), 10**6)
    if not np.isfinite(f).all():
        return None
    x = f[..., 1:].reshape(len(f), -1)
    x = x - x.mean(axis=0)
    n = len(x)
    spec = np.fft.rfft(x, 2 * n, axis=0)
    ac = np.fft.irfft(spec * np.conj(spec), axis=0)[:n].sum(axis=1)
    ac = ac / np.maximum(n - np.arange(n), 1)
    lo, hi = max(3, int(shortest)), min(int(longest), n // 2)
    if hi <= lo or not ac[0] > 0:
        return None
    period = lo + int(np.argmax(ac[lo:hi + 1]))
    best = None
    for a in range(0, min(n - 2 * period, 3 * period) + 1, max(1, period // 6)):
        al = align(f[a:a + period], f[a + period:a + 2 * period], open_end=False,
                   path_weighting=True)
        cost = al.cost / al.length
        if best is None or cost < best[0]:
            best = (cost, a)
    if best is None:
        return None
    a = best[1]
    return cycle_template(f[a:a + period], action, channels, frame_rate,
                          reference_id or f"period {a}-{a + period - 1}")
