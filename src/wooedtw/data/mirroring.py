"""The mirror image of a movement: the same motion done with the other limb.

Mirroring a skeleton's rotations takes two facts about its conventions:

* **which joints pair** (left clavicle with right clavicle; `partner` reads the usual
  spellings: ``Left x`` / ``Right x``, ``l_x`` / ``r_x``, ``x_l`` / ``x_r``, ``LeftX`` /
  ``RightX`` and the Acclaim (CMU) ``lfemur`` / ``rfemur``), and
* **how each joint's rotation reflects** in its own frame. Reflecting a rotation R in the
  plane with unit normal n gives S R S (S the reflection): in quaternion terms the
  component along n is kept and the other two change sign, whatever the Euler order the
  data came in. So each joint has a *mirror axis*: ``x``, ``y`` or ``z``, the axis of its
  frame normal to the body's plane of symmetry, or ``none`` where the two sides' frames
  are already defined as mirror images (Plug-in Gait style "flexion is positive on both
  sides"), so that the values carry over unchanged.

A source states its axes where its conventions are known (`SQUAT_AXES`: the synthetic
skeleton, x to the right in every frame); where they are not, `estimate_reflection` finds
them from data: people stand (and squat) nearly symmetrically, so the right axis is the
one under which each left joint's mirrored rotation best matches its right partner's and
a midline joint's mirrored rotation best matches itself. UI-PRMD's tables
(`UIPRMD_VICON_AXES`, `UIPRMD_KINECT_AXES`) were estimated so (docs/mirroring.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

#: The mirror axes a joint can have, and the quaternion signs (w, x, y, z) of each.
AXES = ("none", "x", "y", "z")
SIGNS = {"none": (1.0, 1.0, 1.0, 1.0), "x": (1.0, 1.0, -1.0, -1.0),
         "y": (1.0, -1.0, 1.0, -1.0), "z": (1.0, -1.0, -1.0, 1.0)}
#: The rule before 0.4 for every joint (kept for templates written without axes).
LEGACY_AXIS = "y"
#: A pair whose best reflection still costs this much (1 - |q.q'| at rest) is not a pair
#: of mirror images (UI-PRMD's 'Left thorax' / 'Right thorax': 0.84 at best).
PAIR_MISFIT = 0.25

_PREFIXES = (("Left ", "Right "), ("Left", "Right"), ("left_", "right_"), ("l_", "r_"),
             ("L_", "R_"), ("l", "r"), ("L", "R"))
_SUFFIXES = (("_l", "_r"), ("_L", "_R"), (" left", " right"), ("_left", "_right"))


def _swap(name: str, a: str, b: str, prefix: bool) -> str | None:
    for x, y in ((a, b), (b, a)):
        if prefix and name.startswith(x) and len(name) > len(x):
            return y + name[len(x):]
        if not prefix and name.endswith(x) and len(name) > len(x):
            return name[:-len(x)] + y
    return None


def spellings(name: str) -> list[str]:
    """Every name the other side's joint of `name` could have (empty for a name with no
    side marker in any spelling: 'C7', 'Pelvis')."""
    out = []
    for rules, prefix in ((_PREFIXES, True), (_SUFFIXES, False)):
        for a, b in rules:
            other = _swap(name, a, b, prefix)
            if other and other != name and other not in out:
                out.append(other)
    return out


def partner(name: str, names: Sequence[str]) -> str | None:
    """The other side's joint of `name` among `names` (None for a midline joint).

    The first spelling that swaps a side marker and names another joint of `names` wins,
    so a single letter ('lfemur' / 'rfemur') pairs only where both joints exist and a
    name like 'lowerback' stays midline."""
    present = set(names)
    return next((other for other in spellings(name) if other in present), None)


def mirror_order(joint_names: Sequence[str]) -> np.ndarray:
    """For each joint, the index of its partner (`partner`); itself for a midline one."""
    names = list(joint_names)
    return np.array([names.index(p) if (p := partner(n, names)) else k
                     for k, n in enumerate(names)])


@dataclass(frozen=True)
class Reflection:
    """How one selection of joints mirrors (see the module docstring).

    Attributes
    ----------
    joint_names : tuple of str
    axes : tuple of str
        Per joint, its mirror axis (one of `AXES`).
    unpaired : tuple of str
        Joints whose names pair but whose rotations are no mirror images (left alone:
        each mirrors as a midline joint).
    source : str
        Where the axes come from ("stated: ...", "estimated from ...").
    vertical : str
        The axis of the joint frames that points up (along the body) at rest, where the
        source states one ("" if not): with the mirror axis it names a joint's motions
        (`motion_words`).
    """

    joint_names: tuple[str, ...]
    axes: tuple[str, ...]
    unpaired: tuple[str, ...] = ()
    source: str = ""
    vertical: str = ""

    def __post_init__(self):
        if len(self.axes) != len(self.joint_names):
            raise ValueError(f"mirror axes: {len(self.axes)} axes for "
                             f"{len(self.joint_names)} joints")
        bad = [a for a in self.axes if a not in AXES]
        if bad:
            raise ValueError(f"mirror axes: {bad[0]!r} is not one of {', '.join(AXES)}")
        if self.vertical not in ("", "x", "y", "z"):
            raise ValueError(f"mirror axes: vertical must be x, y or z, got {self.vertical!r}")
        stray = [j for j in self.unpaired if j not in self.joint_names]
        if stray:
            raise ValueError(f"mirror axes: unpaired joint {stray[0]!r} is not a joint")
        for k, j in enumerate(self.order()):
            if self.axes[j] != self.axes[k]:  # one reflection relates a pair both ways
                raise ValueError(f"mirror axes: {self.joint_names[k]} ({self.axes[k]}) and "
                                 f"its partner {self.joint_names[j]} ({self.axes[j]}) "
                                 f"must have one axis")

    @classmethod
    def of(cls, joint_names: Sequence[str], axes: Mapping[str, str] | str,
           source: str = "", unpaired: Sequence[str] = (), vertical: str = ""
           ) -> Reflection:
        """From a table joint -> axis (every joint named) or one axis for all joints."""
        names = tuple(joint_names)
        if isinstance(axes, str):
            return cls(names, (axes,) * len(names), tuple(unpaired), source, vertical)
        missing = [n for n in names if n not in axes]
        if missing:
            raise ValueError(f"mirror axes: no axis for joint {missing[0]!r} "
                             f"({len(missing)} of {len(names)} joints have none)")
        return cls(names, tuple(str(axes[n]) for n in names), tuple(unpaired), source,
                   vertical)

    def order(self) -> np.ndarray:
        """For each joint, the index of the joint whose rotation it takes when mirrored."""
        names = [n for n in self.joint_names if n not in self.unpaired]
        idx = {n: k for k, n in enumerate(self.joint_names)}
        return np.array([idx[p] if n in names and (p := partner(n, names)) else k
                         for k, n in enumerate(self.joint_names)])

    def signs(self) -> np.ndarray:
        """(K, 4) signs applied to the partner's quaternion."""
        return np.array([SIGNS[a] for a in self.axes])

    def apply(self, frames: np.ndarray) -> np.ndarray:
        """Frames (..., K, 4) as the other side would show them; applying it twice gives
        the frames back."""
        return np.asarray(frames)[..., self.order(), :] * self.signs()

    def subset(self, joint_names: Sequence[str]) -> Reflection:
        """The reflection of a selection of these joints."""
        table = dict(zip(self.joint_names, self.axes, strict=True))
        names = tuple(joint_names)
        return Reflection.of(names, table, self.source,
                             [j for j in self.unpaired if j in names], self.vertical)

    def as_dict(self) -> dict:
        return {"axes": dict(zip(self.joint_names, self.axes, strict=True)),
                "unpaired": list(self.unpaired), "source": self.source,
                "vertical": self.vertical}

    @classmethod
    def from_dict(cls, d: Mapping, joint_names: Sequence[str], where: str) -> Reflection:
        try:
            return cls.of(joint_names, dict(d["axes"]), str(d.get("source", "")),
                          tuple(d.get("unpaired", ())), str(d.get("vertical", "")))
        except (KeyError, TypeError, AttributeError):
            raise ValueError(f"{where}: mirror: expected {{axes: {{joint: axis}}, ...}}"
                             ) from None
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None

    def describe(self) -> str:
        """One line: the pairs and each axis, for logs."""
        order = self.order()
        parts = []
        for k, n in enumerate(self.joint_names):
            j = order[k]
            if j < k:
                continue
            who = n if j == k else f"{n}<->{self.joint_names[j]}"
            parts.append(f"{who}:{self.axes[k]}")
        return f"mirror ({self.source or 'unstated'}): " + ", ".join(parts)


def _misfit(a: np.ndarray, b: np.ndarray) -> float:
    """Median over frames of 1 - |a . b| (a, b: (T, 4))."""
    return float(np.median(1.0 - np.abs(np.einsum("tc,tc->t", a, b))))


def reflection_costs(frames: np.ndarray, joint_names: Sequence[str]) -> pd.DataFrame:
    """For each joint and each axis, how far the mirrored rotation lies from its partner's
    (its own for a midline joint) over `frames` (T, K, 4): median of 1 - |q . q'|."""
    q = np.asarray(frames, dtype=float)
    order = mirror_order(joint_names)
    rows = []
    for k, name in enumerate(joint_names):
        j = order[k]
        rows.append({"joint": name, "partner": joint_names[j] if j != k else "",
                     **{a: _misfit(q[:, k] * SIGNS[a], q[:, j]) for a in AXES}})
    return pd.DataFrame(rows)


def estimate_reflection(frames: Sequence[np.ndarray], joint_names: Sequence[str],
                        default: str = LEGACY_AXIS, tie: float = 0.1,
                        source: str = "") -> tuple[Reflection, pd.DataFrame]:
    """The mirror axes under which a symmetric pose is its own mirror image.

    Parameters
    ----------
    frames : sequence of arrays (T, K, 4)
        Frames in which people hold themselves symmetrically: the standing frames of
        every recording (their first 0.3 s), and every frame of a two-sided movement
        (squat, sit to stand) if there is one.
    joint_names : sequence of str
    default : str
        The axis where nothing tells: a midline joint whose rotation stays at the
        identity (a root relative to its first frame) in a skeleton with no other midline
        joint decided.
    tie : float
        Axes whose cost is within this share of the best one (plus 1e-4) cannot be told
        apart by these frames (a joint that only flexes fits its flexion axis and
        ``none`` alike); among them the axis most joints of the same kind (pair or
        midline) were found to have is taken, as one skeleton keeps one convention.

    Returns
    -------
    Reflection, DataFrame
        The axes, and the cost table (`reflection_costs`) with the choice and why.
    """
    names = list(joint_names)
    q = np.concatenate([np.asarray(f, dtype=float) for f in frames])
    if q.ndim != 3 or q.shape[1:] != (len(names), 4) or not len(q):
        raise ValueError(f"estimate_reflection: frames must be (T, {len(names)}, 4)")
    table = reflection_costs(q, names)
    unpaired = [r.joint for r in table.itertuples()
                if r.partner and min(getattr(r, a) for a in AXES) > PAIR_MISFIT]
    for j in unpaired:  # re-scored as a midline joint, one at a time
        k = names.index(j)
        row = reflection_costs(q[:, [k]], ["alone"]).iloc[0]
        table.loc[k, list(AXES)] = row[list(AXES)].to_numpy(dtype=float)
        table.loc[k, "partner"] = ""
    near = []
    for r in table.itertuples():
        allowed = AXES if r.partner else AXES[1:]  # a midline joint reflects, always
        cost = {a: getattr(r, a) for a in allowed}
        best = min(cost.values())
        near.append([a for a in allowed if cost[a] <= best * (1 + tie) + 1e-4])
    paired = table["partner"].astype(bool).to_numpy()
    chosen, why = [], []
    for k, options in enumerate(near):
        if len(options) == 1:
            chosen.append(options[0])
            why.append("unpaired: no mirror image" if names[k] in unpaired else "best")
            continue
        found = [near[i][0] for i in range(len(names)) if len(near[i]) == 1]
        same = [near[i][0] for i in range(len(names))
                if len(near[i]) == 1 and paired[i] == paired[k]]
        # no midline joint decided: the pairs' reflecting axis is the body's lateral one
        # in frames that both sides share (the synthetic skeleton's)
        kind, what = (same, "pairs" if paired[k] else "midline joints") if same else (
            [a for a in found if a != "none"], "pairs")
        votes = {a: kind.count(a) for a in options}
        pick = max(options, key=lambda a: (votes[a], a == default))
        if not votes[pick]:
            pick, what = (default if default in options else options[0]), ""
        chosen.append(pick)
        why.append(f"tie ({'/'.join(options)}): " + (f"as most {what}" if what else "default"))
    table["axis"] = chosen
    table["why"] = why
    return Reflection(tuple(names), tuple(chosen), tuple(unpaired),
                      source or f"estimated from {len(q)} frames"), table


# ---------------------------------------------------------------------------------------
# Stated per source

#: The synthetic squat skeleton: every frame has x to the subject's right (by
#: construction), so every joint reflects in its x axis.
SQUAT_AXES = "x"

#: UI-PRMD's Vicon angle segments (nothing documents their frames): estimated by
#: `estimate_reflection` from every frame of the deep squats and sits to stand and the
#: standing frames of all five movements (docs/mirroring.md has the cost table). The
#: 'Left/Right thorax' triples are no mirror images of each other (0.88 under any axis).
UIPRMD_VICON_AXES: dict[str, str] = {
    "Head": "x", "Left head": "y", "Right head": "y", "Left neck": "y", "Right neck": "y",
    "Left clavicle": "x", "Right clavicle": "x", "Thorax": "y", "Left thorax": "y",
    "Right thorax": "z", "Pelvis": "y", "Left pelvis": "x", "Right pelvis": "x",
    "Left hip": "y", "Right hip": "y", "Left femur": "none", "Right femur": "none",
    "Left knee": "x", "Right knee": "x", "Left tibia": "none", "Right tibia": "none",
    "Left ankle": "x", "Right ankle": "x", "Left foot": "none", "Right foot": "none",
    "Left toe": "x", "Right toe": "x", "Left shoulder": "none", "Right shoulder": "none",
    "Left elbow": "none", "Right elbow": "none", "Left radius": "x", "Right radius": "x",
    "Left wrist": "none", "Right wrist": "none", "Left upperhand": "x",
    "Right upperhand": "x", "Left hand": "x", "Right hand": "x",
}
UIPRMD_VICON_UNPAIRED = ("Left thorax", "Right thorax")
#: UI-PRMD's Kinect joints, estimated the same way: every joint reflects in its y axis.
UIPRMD_KINECT_AXES = "y"
#: Acclaim ASF/AMC: bone frames are world-aligned and CMU's x is lateral (y up).
ACCLAIM_AXES = "x"


def stated_reflection(source: str, joint_names: Sequence[str]) -> Reflection:
    """The reflection a source states (or that was estimated for it once): 'ui-prmd'
    (Vicon), 'ui-prmd-kinect', 'synthetic', 'plug-in-gait' (a C3D file's angle outputs:
    pairs carry over, the midline ones reflect in y, z is up) and 'acclaim' (ASF/AMC);
    ValueError for an unknown source."""
    names = tuple(joint_names)
    if source == "plug-in-gait":
        axes = {n: ("none" if partner(n, names) else "y") for n in names}
        return Reflection.of(names, axes, "stated: Plug-in Gait (clinical signs on both "
                             "sides)", vertical="z")
    if source == "acclaim":
        return Reflection.of(names, ACCLAIM_AXES, "stated: Acclaim ASF, world-aligned bone "
                             "frames, x lateral", vertical="y")
    if source == "ui-prmd":
        return Reflection.of(names, UIPRMD_VICON_AXES, "estimated for UI-PRMD Vicon angles",
                             [j for j in UIPRMD_VICON_UNPAIRED if j in names], vertical="z")
    if source == "ui-prmd-kinect":
        return Reflection.of(names, UIPRMD_KINECT_AXES, "estimated for UI-PRMD Kinect")
    if source == "synthetic":
        return Reflection.of(names, SQUAT_AXES, "stated: x to the right in every frame",
                             vertical="y")
    raise ValueError(f"mirror: no stated reflection for source {source!r}")


def side_of(name: str, names: Sequence[str]) -> str | None:
    """'left' or 'right' for a joint with a partner in `names`, None for a midline one."""
    other = partner(name, names)
    if other is None:
        return None
    for rules, prefix in ((_PREFIXES, True), (_SUFFIXES, False)):
        for a, b in rules:
            if (name.startswith(a) if prefix else name.endswith(a)) and \
                    _swap(name, a, b, prefix) == other:
                return "left"
            if (name.startswith(b) if prefix else name.endswith(b)) and \
                    _swap(name, a, b, prefix) == other:
                return "right"
    return None


def motion_words(reflection: Reflection, plain: Sequence[str]) -> tuple[tuple[str, ...], ...]:
    """Per joint, the motions its x, y, z rotation components are.

    A joint that reflects in axis a flexes about a (a sagittal motion is its own mirror
    image); with the source's `Reflection.vertical` axis the motion about it is a
    rotation and the third one abduction (sideways tilt for a midline joint: head,
    trunk, pelvis). Joints whose sides share their values (``none``, Plug-in Gait style)
    and sources that state no vertical axis keep `plain`, the source's own words."""
    order = reflection.order()
    out = []
    for k, axis in enumerate(reflection.axes):
        up = reflection.vertical
        if axis == "none" or not up or up == axis:
            out.append(tuple(plain))
            continue
        side = "abduction" if order[k] != k else "sideways tilt"
        words = {axis: "flexion", up: "rotation"}
        out.append(tuple(words.get(c, side) for c in "xyz"))
    return tuple(out)
