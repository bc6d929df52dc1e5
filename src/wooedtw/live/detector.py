"""The monitor's detector: has a repetition begun, of which template variant, and where.

Every template, and its mirror image where `Template.mirror`, keeps a SPRING state
(`wooedtw.dtw.Spring`: subsequence DTW with a free start at every frame) on rest-relative
frames. A match is judged by its cost over what a person standing still at rest would
cost against the same template frames (ratio about 1 for a pose held still, 0 for a
perfect match). A repetition has begun when some variant has a path, started after the
previous repetition ended, that has reached the template frame where the movement is
`onset` of its way from rest, with a ratio at or below the variant's `onset_factor`.

The detector weighs each joint by how far it moves in the template (mean 1,
`detector_weights`): the joints that carry the movement, not those that only add
person-to-person noise; ratios then compare across templates, which CMA-ES weights
(chosen for one action's segments) do not.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..dtw.spring import Spring
from .template import Template


@dataclass(frozen=True)
class Variant:
    """One way a template can be met in a stream: as recorded or mirrored.

    Attributes
    ----------
    template : Template
    index : int
        The template's index among the monitor's templates.
    side : str
        'as recorded' or 'mirrored'.
    reference, weights : ndarray
        The reference as compared (m, K, 4; rest-relative, or as it is) and the
        template's joint weights (K,), on this side.
    still : ndarray
        The pose of a person at rest in those frames (K, 4): the detector's yardstick.
    follower_reference, follower_weights : ndarray
        What the follower aligns: the same, or with turning pseudo-joints (m, 2 K, 4).
    """

    template: Template
    index: int
    side: str
    reference: np.ndarray
    weights: np.ndarray
    follower_reference: np.ndarray
    follower_weights: np.ndarray
    still: np.ndarray

    @property
    def n_frames(self) -> int:
        return int(self.reference.shape[0])


def variants_of(templates: Sequence[Template]) -> list[Variant]:
    """Every template's variants, in order (as recorded, then mirrored)."""
    out = []
    for ti, t in enumerate(templates):
        for (side, ref, rest, w), (fref, fw) in zip(t.variants(), t.follower_variants(),
                                                    strict=True):
            out.append(Variant(t, ti, side, ref, w, fref, fw, t.still_pose(rest)))
    return out


def still_cost(reference: np.ndarray, still: np.ndarray) -> np.ndarray:
    """Per template frame and joint (m, K), the local cost of the pose at rest against the
    reference: ``1 - |still . ref_j|`` (for rest-relative frames, ``1 - |w_j|``)."""
    return 1.0 - np.abs(np.einsum("mkc,kc->mk", reference, still))


def detector_weights(reference: np.ndarray, weights: np.ndarray,
                     still: np.ndarray | None = None) -> np.ndarray:
    """Per joint, the largest local cost of the template against the pose at rest
    (`still`; the identity for rest-relative frames), times the template's own joint weight
    (which keeps joints with large non-functional motion, such as hands, out), scaled to
    mean 1; a joint that never moves gets a small floor."""
    if still is None:
        still = np.tile([1.0, 0.0, 0.0, 0.0], (reference.shape[1], 1))
    peak = still_cost(reference, still).max(axis=0)
    peak = np.maximum(peak, 0.02 * peak.max()) * np.maximum(weights, 0.0)
    return peak / peak.mean() if peak.mean() > 0 else np.ones_like(peak)


def own_weights(v: Variant) -> np.ndarray:
    """A template's own detector weights (`Template.detector_weights`) on variant `v`'s
    side, scaled to mean 1."""
    w = np.asarray(v.template.detector_weights, dtype=np.float64)
    if v.side == "mirrored":
        w = w[v.template.mirror_rule().order()]
    return w / w.mean()


class Detector:
    """SPRING over every variant (see the module docstring).

    Parameters
    ----------
    variants : sequence of Variant
    onset : float
        Share of the way from rest to the template's peak at which the movement counts
        as under way (`MonitorConfig.onset`).
    onset_factor : float
        Threshold of a variant whose template has no `onset_factor` of its own.
    weighted : bool
        Detector weights from the templates' own weights too (``detector: weighted``).
    stall_share : float
        Share of the way to the template's peak before which a halt is a stall
        (`stall_frames`, for the follower).
    min_tempo : float
        A match must take at least this share of the template frames it covers in stream
        frames (0: any; the monitor passes ``1 / max_length``, the same bound the other
        way).
    prune : float, optional
        SPRING drops the paths that can no longer reach this ratio (`wooedtw.dtw.Spring`'s
        `prune`); None: none.

    Attributes
    ----------
    spring : wooedtw.dtw.Spring
        The state; its `best_ratio`, `end_ratio` and `lowest` after each `step`.
    first_frames : ndarray of int
        Per variant, the template frame a match must reach (the onset).
    stall_frames : ndarray
        Per variant, `stall_share` times the frame of the template's peak.
    lead_in : ndarray of int
        Per variant, the frames of the template's first segment (its rest lead-in).
    """

    def __init__(self, variants: Sequence[Variant], onset: float, onset_factor: float,
                 weighted: bool = False, stall_share: float = 0.45,
                 min_tempo: float = 0.0, prune: float | None = None):
        self.variants = list(variants)
        self.min_tempo = float(min_tempo)
        det_w = [own_weights(v) if v.template.detector_weights is not None else
                 detector_weights(v.reference, v.weights if weighted
                                  else np.ones_like(v.weights), v.still)
                 for v in self.variants]
        first, still, stall = [], [], []
        for v, w in zip(self.variants, det_w, strict=True):
            # how far each template frame is from the template's rest (a motionless
            # person's cost there), and its running sum: the yardstick of a match
            # w.sum() - |.| @ w, not (1 - |.|) @ w: the same cost, rounded as it always was
            dev = np.maximum(w.sum() - np.abs(np.einsum("mkc,kc->mk", v.reference,
                                                        v.still)) @ w, 0.0)
            first.append(int(np.argmax(dev >= onset * dev.max())))
            still.append(np.maximum(np.cumsum(dev), 1e-9))
            stall.append(stall_share * int(np.argmax(dev)))
        self.first_frames = np.array(first, dtype=np.int64)
        self.stall_frames = np.array(stall)
        self.onset_factors = np.array([onset_factor if v.template.onset_factor is None
                                    else v.template.onset_factor for v in self.variants])
        self.lead_in = np.array([int(np.sum(np.asarray(v.template.segments)
                                            == v.template.segments[0]))
                                 for v in self.variants], dtype=np.int64)
        self.weights = det_w
        # templates in single precision: half the memory swept per frame, the same events
        # on every published session table (tests/test_monitor_events.py)
        self.spring = Spring([v.reference for v in self.variants], det_w, yardsticks=still,
                             first_frames=self.first_frames, max_ratios=self.onset_factors,
                             dtype=np.float32, prune=prune)
        self.seen = self.spring.seen

    def reset(self) -> None:
        self.spring.reset()

    def step(self, relative_frame: np.ndarray, t: int) -> int:
        """Stream frame `t`, rest-relative (its unmeasured joints marked in `seen`): the
        variant to follow (lowest ratio at or below its threshold), or -1.

        A match that reached its template frame in fewer stream frames than
        `min_tempo` of the template frames it covers is none: subsequence DTW can take
        many template frames against one stream frame (a pose half-way through rising
        from a squat matches the way down), which no repetition does."""
        v = self.spring.push(relative_frame, t)
        if v >= 0 and self.min_tempo > 0:
            sp = self.spring
            j = int(sp.best_frame[v])
            if t - sp.started(v, j) + 1 < self.min_tempo * (j + 1):
                return -1
        return v

    @property
    def after(self) -> int:
        """Matches must start after this stream frame."""
        return self.spring.after

    def forget(self, after: int) -> None:
        """No match may reach back into frames up to `after` (a repetition's end)."""
        self.spring.forget(after)

    def drop_before(self, after: int) -> None:
        """No match may reach back into frames up to `after`; later ones are kept."""
        self.spring.drop_before(after)

    def onset_start(self, v: int) -> int:
        """Where variant `v`'s best match began: the frame at which it reached the onset
        frame, less the template frames before it (the path's own start is not defined
        over standing still, where the template's rest frames cost next to nothing)."""
        sp = self.spring
        return sp.reached(v, int(sp.best_frame[v])) - int(self.first_frames[v])

    def complete_start(self, v: int) -> int:
        """The same for variant `v`'s complete match ending now."""
        return (self.spring.reached(v, self.variants[v].n_frames - 1)
                - int(self.first_frames[v]))
