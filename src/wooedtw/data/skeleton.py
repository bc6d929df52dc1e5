"""The 19-joint skeleton of the squat study (OptiTrack-style, rooted at the hips).

Axes of every joint frame: x to the subject's right, y up, z forward; flexion is a
rotation about x. The root's rotation is relative to its pose at the start of the motor
action, every other joint's relative to its parent.
"""

from __future__ import annotations

#: (name, parent) in an order where every parent precedes its children.
SQUAT_SKELETON: tuple[tuple[str, str | None], ...] = (
    ("hips", None),
    ("spine", "hips"),
    ("chest", "spine"),
    ("neck", "chest"),
    ("head", "neck"),
    ("l_shoulder", "chest"),
    ("l_upper_arm", "l_shoulder"),
    ("l_forearm", "l_upper_arm"),
    ("l_hand", "l_forearm"),
    ("r_shoulder", "chest"),
    ("r_upper_arm", "r_shoulder"),
    ("r_forearm", "r_upper_arm"),
    ("r_hand", "r_forearm"),
    ("l_thigh", "hips"),
    ("l_shin", "l_thigh"),
    ("l_foot", "l_shin"),
    ("r_thigh", "hips"),
    ("r_shin", "r_thigh"),
    ("r_foot", "r_shin"),
)
JOINTS: tuple[str, ...] = tuple(name for name, _ in SQUAT_SKELETON)
SQUAT_SEGMENTS: tuple[str, ...] = ("preparation", "going down", "is down", "going up",
                                   "wrap-up")
