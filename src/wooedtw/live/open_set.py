"""Movement no template is of: a repetition the monitor followed that is not its
template's action (a warm-up, arm circles, an exercise it was not given).

The detector and the follower weigh the channels that carry a template's movement; a
movement of other channels, or another movement of the same ones, can still match such a
template closely enough. At a repetition's end the monitor therefore asks once more, of
**every** channel: its **whole-body cost** is the mean local cost with uniform channel
weights along the offline DTW alignment of its frames, relative to its own rest (its
first frames), to the template (`repetition_cost`), the same quantity that `own_costs`
gives for each of the template's action's own executions in the template recordings
(each against the template, relative to its own rest, on its better side). The
template's yardstick (`yardstick`) is the largest of those own costs times the step from
the second largest to the largest, what one more execution of its own could add (the
spread of its own executions, leave one out); a repetition whose cost is more than
`MonitorConfig.reject_factor` yardsticks is not counted (`Repetition.rejected`).

Nothing of another action enters a template's yardstick, so leaving an exercise out of
the templates leaves every other template's rule as it was. A template with fewer than
two own costs (a spread needs two executions besides the template; or a templates file
written without them) rejects nothing.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..data.rotations import rest_pose
from ..dtw.alignment import align
from .template import Template


def body_cost(frames: np.ndarray, reference: np.ndarray, open_end: bool = False) -> float:
    """The whole-body cost of `frames` (n, K, 4) against `reference` (m, K, 4), both as
    the template compares them: the mean over their offline DTW alignment of
    ``sum_k (1 - |q_k . r_k|)``, every channel weighted 1 (with `open_end`, against the
    reference's best prefix: a movement cut short). The alignment is made with uniform
    weights, not along the follower's path: on the physio-imu sessions its rule leaves
    fewer false detections at the same misses (docs/open-set.md)."""
    frames = np.asarray(frames, dtype=np.float64)
    return float(align(frames, reference, np.ones(reference.shape[1]),
                       open_end=open_end).normalized_cost)


def repetition_cost(template: Template, frames: np.ndarray, reference: np.ndarray,
                    lead: int, open_end: bool = False) -> float:
    """`body_cost` of a repetition's frames as received (n, K, 4) against one of the
    template's variants' `reference`: relative to the repetition's own rest, the mean
    pose of its first `lead` frames (the template's lead-in), as `own_cost` takes each own
    execution relative to its own; not to the stream's rest, which drifts over a session
    and would charge every channel for it."""
    frames = np.asarray(frames, dtype=np.float64)
    rest = rest_pose(frames[: max(1, min(int(lead), len(frames)))])
    return body_cost(template.compared(rest, frames), reference, open_end)


def own_rest(rotations: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """An execution's own rest pose: the mean of the frames of its first segment."""
    seg = np.asarray(segments)
    return rest_pose(np.asarray(rotations)[seg == seg[0]])


def own_cost(template: Template, rotations: np.ndarray, segments: np.ndarray) -> float:
    """`body_cost` of one execution (its rotations and segments, relative to its own
    rest, the frames of its first segment) against the template, on the template's
    better side (either, where it is mirrored)."""
    rest = own_rest(rotations, segments)
    ref = template.variants()[0][1]
    sides = [template.compared(rest, rotations)]
    if template.mirror:  # done with the other limb: mirrored, it is the template's side
        sides.append(template.compared(template.mirrored(rest), template.mirrored(rotations)))
    return min(body_cost(x, ref) for x in sides)


def own_costs(template: Template, executions: Iterable) -> tuple[float, ...]:
    """`own_cost` of each of the template's action's other executions (recordings with
    `rotations` and `segments`; the template's own reference is left out by id)."""
    return tuple(own_cost(template, r.rotations, r.segments) for r in executions
                 if r.id != template.reference_id)


#: own costs a template needs before it judges: a spread needs two
MIN_OWN = 2


def yardstick(costs) -> float:
    """The largest own cost times its step from the second largest: what one more own
    execution could cost, by the spread of those there are; NaN with fewer than
    `MIN_OWN` (or a second largest of 0)."""
    c = np.sort(np.asarray(costs, dtype=np.float64))
    if len(c) < MIN_OWN or not c[-2] > 0:
        return float("nan")
    return float(c[-1] * c[-1] / c[-2])
