"""Repetitions inside labelled segments: where a label marks a bout of an exercise (a
"squat" segment holding two squats), the repetitions in it, found by a signal.

The rule, per segment and signal (a `SegmentSignal` on the take's positions or angles,
e.g. the root's height for squats, each knee's height for knee raises): the signal's
excursion ``e`` from its resting value (its 5th percentile in the segment, the 95th for a
dropping signal) to its extreme (the 99th percentile; the 1st), 0 at rest and 1 at the
extreme. Every peak of ``e`` at least `height` high, standing `prominence` above its
surroundings and `min_gap_s` after the last (`scipy.signal.find_peaks`), is a
repetition. It starts where ``e`` last fell below `leave` before the peak (after the
previous peak), else at the lowest ``e`` between the two peaks (repetitions back to
back), and ends where ``e`` first falls below `leave` after it, else at the lowest ``e``
before the next peak. A repetition whose ``e`` at its start or its end is above `rest`
(cut off by the segment's edge: a half jack at a recording's start) is left out and
counted. With ``side: either`` a signal and its left/right mirror each give repetitions,
each named by its side (the repetitions of a knee raise alternating legs).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.signal import find_peaks

from ..settings import Settings
from .mirroring import side_of
from .segmenting import SegmentSignal
from .takes import Take


@dataclass(frozen=True)
class RepetitionRule(Settings):
    """The rule of the module docstring (every field is a config key).

    Attributes
    ----------
    height : float
        Smallest peak of the excursion (share of the way to the segment's extreme).
    prominence : float
        How far a peak must stand above the excursion around it.
    min_gap_s : float
        Seconds at least between two peaks of one signal.
    leave : float
        Below this excursion the signal is at rest (a repetition's start and end).
    rest : float
        A repetition whose excursion at its start or end is above this is cut off by the
        segment's edge, and left out.
    """

    section = "repetition_rule"
    height: float = 0.5
    prominence: float = 0.3
    min_gap_s: float = 0.3
    leave: float = 0.1
    rest: float = 0.25

    def check(self) -> None:
        if not 0 < self.leave < self.rest < self.height <= 1:
            raise ValueError("leave: need 0 < leave < rest < height <= 1, got "
                             f"{self.leave}, {self.rest}, {self.height}")
        if not 0 < self.prominence <= 1:
            raise ValueError(f"prominence: must be in (0, 1], got {self.prominence}")
        if not 0 < self.min_gap_s <= 60:
            raise ValueError(f"min_gap_s: must be in (0, 60] s, got {self.min_gap_s}")


def excursions(signal: np.ndarray, frame_rate: float, rule: RepetitionRule,
               direction: str) -> tuple[list[tuple[int, int]], int]:
    """The repetitions (first, last frame, inclusive) of one signal in one segment, and
    how many were cut off by its edges (see the module docstring)."""
    s = np.asarray(signal, dtype=np.float64)
    if direction == "drop":
        s = -s
    good = np.isfinite(s)
    if good.sum() < 3:
        return [], 0
    s = np.where(good, s, np.interp(np.arange(len(s)), np.flatnonzero(good), s[good]))
    lo, hi = np.percentile(s, 5), np.percentile(s, 99)
    if not hi > lo:
        return [], 0
    e = (s - lo) / (hi - lo)
    peaks, _ = find_peaks(e, height=rule.height, prominence=rule.prominence,
                          distance=max(1, int(rule.min_gap_s * frame_rate)))
    out, cut = [], 0
    for i, p in enumerate(peaks):
        lo_i = peaks[i - 1] if i else 0
        hi_i = peaks[i + 1] if i + 1 < len(peaks) else len(e) - 1
        left = np.flatnonzero(e[lo_i:p] < rule.leave)
        right = np.flatnonzero(e[p:hi_i + 1] < rule.leave)
        a = lo_i + (left[-1] if left.size else int(np.argmin(e[lo_i:p + 1])))
        b = p + (right[0] if right.size else int(np.argmin(e[p:hi_i + 1])))
        if e[a] > rule.rest or e[b] > rule.rest or b <= a:
            cut += 1
            continue
        out.append((int(a), int(b)))
    return out, cut


def split_segments(take: Take, segments: pd.DataFrame, signals: Mapping[str, SegmentSignal],
                   rule: RepetitionRule | None = None,
                   say: Callable[[str], None] | None = None) -> pd.DataFrame:
    """The repetitions in a take's labelled segments (rows with ``first``, ``last``
    (inclusive, 0-based) and ``label``): an annotation table (recording, start, end
    exclusive, label, side, segment). A label without a signal in `signals` is left out."""
    rule = rule or RepetitionRule()
    rule.check()
    rows = []
    zeros = np.zeros((take.n_frames, 0, 3))
    angles = take.angles if take.angles is not None else zeros
    positions = take.positions if take.positions is not None else zeros
    for k, seg in enumerate(segments.itertuples(index=False)):
        sig = signals.get(seg.label)
        if sig is None:
            continue
        a, b = int(seg.first), int(seg.last)
        sides = [sig, sig.mirrored(take.position_names or take.angle_names)] \
            if sig.side == "either" else [sig]
        found = []
        lost = 0
        for s in sides:
            s.check_names(take.position_names, take.angle_names)
            values = s.extract(angles[a:b + 1], positions[a:b + 1], take.angle_names,
                               take.position_names)
            direction = s.direction if s.direction != "auto" else "rise"
            got, cut = excursions(values, take.frame_rate, rule, direction)
            lost += cut
            names = s.markers or s.distance or (s.angle,)
            side = side_of(names[0], take.position_names or take.angle_names) \
                if len(sides) == 2 else ""
            found += [(a + x, a + y, side or "") for x, y in got]
        for x, y, side in sorted(found):
            rows.append({"recording": take.id, "start": x, "end": y + 1, "label": seg.label,
                         "side": side, "segment": k})
        if say is not None and lost:
            say(f"{take.id}: {seg.label} frames {a}-{b}: {lost} repetition"
                f"{'s' * (lost > 1)} cut off by the segment's edge, left out")
    return pd.DataFrame(rows, columns=["recording", "start", "end", "label", "side",
                                       "segment"])
