"""Body landmarks of a camera pose estimator as the aligner's channels.

A pose estimator run on video (MediaPipe Pose / BlazePose: 33 landmarks per frame, x and
y in the image's width and height, z a depth on the scale of x, optionally a visibility
per landmark) gives points, not rotations. Each frame's points are first **normalised on
their own**, per axis to [0, 1] over the landmarks found in that frame (min-max), which
removes where the person stands and how large they appear (the normalisation of the
RepCount pose features, so on those it changes nothing); then each kept landmark becomes
a vector channel (`wooedtw.data.channels`):

- ``positions`` (the default): the landmark's normalised position less 0.5, x and y (``dims:
  2``, the default) or x, y and z, lifted at scale 1; channel name the landmark's
  (``left_wrist``), unit ``frame``;
- ``directions``: the unit vector from one landmark to the next along each bone of
  `BONES` between kept landmarks; channel name ``a>b`` (``left_elbow>left_wrist``),
  unit ``direction``.

Which to use was measured on the 102 RepCount-A videos (docs/camera-pose.md): counting
each video's repetitions from its own first one, positions in 2-D missed least; z, which
the estimator guesses from one image, added noise.

A frame in which no person was found, a landmark with visibility under `min_visibility`,
and a normalisation over fewer than two distinct values on an axis are missing (NaN), never
zeros. The channels' names say how each is made from a frame's landmarks, so a stream of
landmark lines (`wooedtw.live.stream`) is turned into a templates file's channels by
`landmark_frame` alone.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np

from ..settings import Settings
from .channels import Channel, lift

#: MediaPipe Pose's 33 landmarks, in its order
MEDIAPIPE = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye",
    "right_eye_outer", "left_ear", "right_ear", "mouth_left", "mouth_right",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist",
    "right_wrist", "left_pinky", "right_pinky", "left_index", "right_index", "left_thumb",
    "right_thumb", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle",
    "right_ankle", "left_heel", "right_heel", "left_foot_index", "right_foot_index")

#: the landmarks kept by default: head, arms and legs without hands, feet and face detail
BODY = ("nose", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
        "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee",
        "left_ankle", "right_ankle")

#: bones between landmarks, parent first (directions)
BONES = (("left_shoulder", "left_elbow"), ("left_elbow", "left_wrist"),
         ("right_shoulder", "right_elbow"), ("right_elbow", "right_wrist"),
         ("left_hip", "left_knee"), ("left_knee", "left_ankle"),
         ("right_hip", "right_knee"), ("right_knee", "right_ankle"),
         ("left_shoulder", "left_hip"), ("right_shoulder", "right_hip"),
         ("left_shoulder", "right_shoulder"), ("left_hip", "right_hip"),
         ("left_shoulder", "nose"), ("right_shoulder", "nose"))

REPRESENTATIONS = ("positions", "directions")
#: the units that mark a channel as made from landmarks
POSITION_UNIT, DIRECTION_UNIT = "frame", "direction"


@dataclass(frozen=True)
class LandmarkOptions(Settings):
    """How landmarks become channels (the ``landmarks`` reader's own options).

    Attributes
    ----------
    representation : {'positions', 'directions'}
        Per kept landmark its normalised position, or per bone between kept landmarks its
        direction (see the module docstring).
    dims : int
        2 (x, y) or 3 (x, y, z).
    keep : tuple of str
        The landmarks kept, by MediaPipe name (empty: `BODY`).
    min_visibility : float
        A landmark whose visibility (a 4th value per landmark, where given) is below this
        is missing; 0 keeps every landmark given.
    """

    section = "options"
    representation: str = "positions"
    dims: int = 2
    keep: tuple[str, ...] = ()
    min_visibility: float = 0.5

    def check(self) -> None:
        if self.representation not in REPRESENTATIONS:
            raise ValueError(f"representation: one of {', '.join(REPRESENTATIONS)}, got "
                             f"{self.representation!r}")
        if self.dims not in (2, 3):
            raise ValueError(f"dims: 2 or 3, got {self.dims}")
        unknown = [k for k in self.keep if k not in MEDIAPIPE]
        if unknown:
            raise ValueError(f"keep: {unknown[0]!r} is no MediaPipe landmark (e.g. "
                             "left_wrist)")
        if len(set(self.keep)) != len(self.keep):
            raise ValueError(f"keep: each landmark once, got {list(self.keep)}")
        if not 0 <= self.min_visibility <= 1:
            raise ValueError(f"min_visibility: must be in [0, 1], got {self.min_visibility}")
        if self.representation == "directions" and not self.bones():
            raise ValueError("keep: no bone of BONES joins two kept landmarks")

    def kept(self) -> tuple[str, ...]:
        return self.keep or BODY

    def bones(self) -> tuple[tuple[str, str], ...]:
        kept = set(self.kept())
        return tuple(b for b in BONES if b[0] in kept and b[1] in kept)

    def channels(self) -> tuple[Channel, ...]:
        axes = "xyz"[:self.dims]
        if self.representation == "positions":
            return tuple(Channel(n, "vector", 1.0, f"{POSITION_UNIT} {axes}")
                         for n in self.kept())
        return tuple(Channel(f"{a}>{b}", "vector", 1.0, f"{DIRECTION_UNIT} {axes}")
                     for a, b in self.bones())


def normalised(points: np.ndarray, min_visibility: float = 0.5) -> np.ndarray:
    """Landmarks (T, L, 3) or with visibility (T, L, 4) min-max normalised per frame and
    axis over the landmarks found (NaN where missing: not visible enough, or a frame
    without a person, given as NaN or as every value 0)."""
    p = np.array(points, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] not in (3, 4):
        raise ValueError(f"landmarks: expected shape (frames, landmarks, 3 or 4), got "
                         f"{p.shape}")
    xyz = p[..., :3].copy()
    if p.shape[2] == 4:
        with np.errstate(invalid="ignore"):
            xyz[~(p[..., 3] >= min_visibility)] = np.nan
    xyz[(xyz == 0).all(axis=(1, 2))] = np.nan  # a frame of zeros: nobody found
    xyz[~np.isfinite(xyz).all(axis=-1)] = np.nan
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)  # frames with nobody: all NaN
        lo = np.nanmin(xyz, axis=1, keepdims=True)
        span = np.nanmax(xyz, axis=1, keepdims=True) - lo
        out = (xyz - lo) / np.where(span > 1e-9, span, np.nan)
    return out


def _recipe(channels) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Per channel the landmark indices (from, to; from -1 for a position) and whether it
    uses z, where every channel is made from landmarks; else None (worked out once per
    set of channels: a stream asks for every line)."""
    return _recipe_of(tuple(channels))


@functools.lru_cache(maxsize=32)
def _recipe_of(channels: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    idx = {n: i for i, n in enumerate(MEDIAPIPE)}
    src, dst, three = [], [], []
    for c in channels:
        kind, _, axes = c.unit.partition(" ")
        if kind not in (POSITION_UNIT, DIRECTION_UNIT) or axes not in ("xy", "xyz"):
            return None
        if kind == POSITION_UNIT:
            a, b = "", c.name
        else:
            a, _, b = c.name.partition(">")
            if a not in idx:
                return None
        if b not in idx:
            return None
        src.append(idx[a] if a else -1)
        dst.append(idx[b])
        three.append(axes == "xyz")
    return np.array(src), np.array(dst), np.array(three)


def _checked_recipe(channels):
    recipe = _recipe(channels)
    if recipe is None:
        raise ValueError("channels: not all made from landmarks (units 'frame xy', "
                         "'direction xyz', ...)")
    return recipe


def is_landmark_channels(channels) -> bool:
    """Whether every channel is made from landmarks (a templates file of camera pose)."""
    return bool(channels) and _recipe(channels) is not None


def channel_values(points: np.ndarray, channels, min_visibility: float = 0.5,
                   names=MEDIAPIPE) -> np.ndarray:
    """Landmarks (T, L, 3 or 4), named `names`, as the frames (T, C, 4) of landmark
    `channels` (`LandmarkOptions.channels`; each channel's name and unit say how it is
    made); NaN where missing."""
    recipe = _checked_recipe(channels)
    names = tuple(names)
    if names != MEDIAPIPE:
        order = {n: i for i, n in enumerate(names)}
        needed = {MEDIAPIPE[i] for i in np.concatenate(recipe[:2]) if i >= 0}
        absent = sorted(needed - set(order))
        if absent:
            raise ValueError(f"landmarks: no {absent[0]!r} among the {len(names)} given")
        full = np.full(np.shape(points)[:1] + (len(MEDIAPIPE),) + np.shape(points)[2:],
                       np.nan)
        for n, i in order.items():
            if n in MEDIAPIPE:
                full[:, MEDIAPIPE.index(n)] = np.asarray(points)[:, i]
        points = full
    return _from_normalised(normalised(points, min_visibility), recipe)


def normalised_channel_values(p: np.ndarray, channels) -> np.ndarray:
    """`channel_values` of landmarks already `normalised` (T, 33, 3), in MediaPipe's
    order."""
    recipe = _checked_recipe(channels)
    return _from_normalised(p, recipe)


def _from_normalised(p: np.ndarray, recipe) -> np.ndarray:
    src, dst, three = recipe
    x = p[:, dst] - np.where(src[None, :, None] >= 0, p[:, np.maximum(src, 0)], 0.5)
    x[:, ~three, 2] = 0.0
    x[~np.isfinite(x).all(axis=-1)] = np.nan
    bone = src >= 0
    if bone.any():
        n = np.linalg.norm(x[:, bone], axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            x[:, bone] = np.where(n > 1e-9, x[:, bone] / n, np.nan)
    return lift(x, 1.0)


def landmark_frames(points: np.ndarray, names=MEDIAPIPE,
                    opts: LandmarkOptions | None = None) -> tuple[np.ndarray, tuple]:
    """Landmarks (T, L, 3 or 4) named `names` as the aligner's frames (T, C, 4) and their
    channels, by `opts` (see the module docstring); NaN where missing."""
    opts = opts or LandmarkOptions()
    channels = opts.channels()
    return channel_values(points, channels, opts.min_visibility, names), channels


def _swapped(name: str) -> str:
    def one(n):
        for a, b in (("left_", "right_"), ("right_", "left_")):
            if n.startswith(a):
                return b + n[len(a):]
        return n
    return ">".join(one(p) for p in name.split(">"))


def mirror_image(frames: np.ndarray, channels) -> np.ndarray:
    """Frames (..., C, 4) of landmark `channels` as the mirror image of the video would
    give them (x flipped, left and right swapped): a person filmed facing the other way,
    or the other arm or leg leading."""
    names = [c.name for c in channels]
    if _recipe(channels) is None:
        raise ValueError("channels: not all made from landmarks")
    order = [names.index(_swapped(n)) if _swapped(n) in names else k
             for k, n in enumerate(names)]
    out = np.array(frames, dtype=np.float64)[..., order, :]
    out[..., 1] *= -1.0
    return out
