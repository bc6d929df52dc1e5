"""What the monitor says: one `FrameResult` per frame, one `Repetition` per repetition."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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
    match_ratio : float
        The detector's judgement of the match that started the repetition: its cost over
        what standing still would cost against the same template frames (0 a perfect
        match, 1 no better than not moving).
    execution : str
        How it was done, where templates show execution types (``correct``, ``too
        fast``, ...): the type that fits the repetition best (`Follower.execution_of`).
    complete : bool
        False for the repetition in progress when the stream ended (`Monitor.finish`)
        that had not got near its template's end.
    body_ratio : float
        Its whole-body cost over its template's yardstick (`wooedtw.live.open_set`: about
        1 or less for the action's own executions); NaN where the template has no
        `Template.own_costs`.
    rejected : bool
        Its body ratio is above `MonitorConfig.reject_factor`: a movement that is not
        the template's action, which the monitor does not count (`Monitor.rejected`).
    duration_s, tempo : float
        Length in seconds, and that length over the reference's.
    segment_frames : dict
        Stream frames spent in each segment (by the alignment) against the reference's.
    reference_frames : list of int
        For each stream frame first..last, the reference frame the final alignment matches
        it to (the path's last cell in that frame): the repetition's labels as known once
        it has ended, which an app can keep for the session's record.
    verdict : dict, optional
        With an assessor for the action (`wooedtw.live.Assessor`): ``correct``,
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
    match_ratio: float = float("nan")
    execution: str = ""
    complete: bool = True
    body_ratio: float = float("nan")
    rejected: bool = False

    def as_dict(self) -> dict:
        return {"event": "rejected" if self.rejected else "repetition",
                **{k: _plain(v) for k, v in self.__dict__.items()}}


@dataclass
class FrameResult:
    """What the monitor says of one frame: `state` is 'calibrating', 'idle', 'active' or
    'missing'; while active, the action, side, matching reference frame, its segment and
    the progress through the reference; `event` is set on the frame a repetition ends,
    `rejected` instead where it was not its template's action (`Repetition.rejected`);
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
    rejected: Repetition | None = None

    def as_dict(self) -> dict:
        return {k: _plain(v) for k, v in self.__dict__.items()
                if k not in ("event", "rejected") and v is not None}


def _plain(v):
    """numpy scalars as Python numbers (for JSON)."""
    return v.item() if isinstance(v, np.generic) else v


def frame_matches(path: np.ndarray) -> np.ndarray:
    """Per stream frame of a warping path (i, j), in order, the reference frame j of its
    last cell (a DTW path visits every stream frame)."""
    return path[np.flatnonzero(np.diff(path[:, 0], append=path[-1, 0] + 1)), 1]
