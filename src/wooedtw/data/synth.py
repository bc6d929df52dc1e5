"""A realistic synthetic squat data set: the default of the reproduction and of many tests.

The paper's recordings (95 squats of 49 subjects, OptiTrack, 19 joints, 120 Hz) are not
public. This generator produces data on which the paper's phenomena can honestly appear:

- the five segments, labelled per frame from the generator's own timeline;
- per-subject style (depth, tempo, stance width, toe-out, trunk lean, arm style: arms
  forward, crossed or on the hips) and per-repetition variation of timing and depth;
- pauses (hesitations) inside going down and going up, the timing changes that plain DTW's
  preference for short paths gets wrong;
- non-functional, high-variance motion of head and hands (the trap for variance-based
  weights) and a little postural sway everywhere;
- sensor noise, quaternion sign flips and short occlusion gaps (NaN) in the raw output,
  which `generate` fills by spherical interpolation as ingestion does;
- the true time warp: every frame's position on a common action clock (`Recording.truth`,
  segment index plus progress through the segment, divided by the number of segments).

**Incorrect squats** (`generate(cfg, correctness="incorrect")`): the same subjects, each
doing `incorrect_reps` repetitions with one fault each, taken in turn from the enabled
ones (`FAULTS`; a fault whose severity range is (0, 0) is off): too shallow, knees caving
in (valgus), heels lifting, trunk falling forward. Their random draws come from a stream
of their own, so the correct recordings are the same with or without them.

Everything is deterministic from `SquatConfig.seed`. Joint angle ranges were checked
against the UI-PRMD deep squats (see `docs` in the README, section "Synthetic squats").
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np
from scipy.spatial.transform import Rotation

from ..settings import Settings
from .mirroring import stated_reflection
from .recording import Dataset, Recording
from .rotations import fill_gaps, relative_to_first, to_wxyz
from .skeleton import JOINTS, SQUAT_SEGMENTS

ARM_STYLES = ("forward", "crossed", "hips")
#: The faults of incorrect squats: name -> (SquatConfig severity field, joints it shows in).
FAULTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "shallow": ("shallow_share", ("l_thigh", "r_thigh", "l_shin", "r_shin", "hips")),
    "knee_valgus": ("valgus_deg", ("l_thigh", "r_thigh", "l_shin", "r_shin")),
    "heel_lift": ("heel_lift_deg", ("l_foot", "r_foot", "l_shin", "r_shin")),
    "trunk_forward": ("trunk_forward_deg", ("hips", "spine", "chest")),
}


@dataclass(frozen=True)
class SquatConfig(Settings):
    """Every knob of the generator; the defaults give the paper's scale.

    Durations are in seconds at tempo 1, angles in degrees, ranges are (low, high) of a
    uniform draw.
    """

    section: ClassVar[str] = "synth"

    n_subjects: int = 49  #: number of subjects
    n_recordings: int = 95  #: number of recordings; every subject has at least one
    frame_rate: float = 120.0  #: frames per second
    seed: int = 20260517  #: seeds every random choice
    preparation_s: tuple[float, float] = (0.4, 1.0)  #: seconds standing before the descent
    down_s: tuple[float, float] = (0.9, 1.4)  #: seconds of the descent
    bottom_s: tuple[float, float] = (0.1, 0.6)  #: seconds held at the bottom
    up_s: tuple[float, float] = (0.8, 1.3)  #: seconds of the ascent
    wrapup_s: tuple[float, float] = (0.3, 0.8)  #: seconds standing after the ascent
    tempo: tuple[float, float] = (0.75, 1.35)  #: a subject's factor on every duration
    rep_jitter: float = 0.12  #: relative sd of each duration from one repetition to the next
    depth: tuple[float, float] = (0.7, 1.0)  #: a subject's share of the full squat depth
    depth_jitter: float = 0.04  #: relative sd of the depth from one repetition to the next
    knee_deg: float = 145.0  #: degrees of knee flexion at full depth
    hip_deg: float = 125.0  #: degrees of hip flexion (thigh against pelvis) at full depth
    pelvis_tilt_deg: float = 35.0  #: degrees of forward tilt of the pelvis at full depth
    ankle_deg: float = 30.0  #: degrees of ankle dorsiflexion at full depth
    spine_deg: float = 18.0  #: degrees of spine flexion and of chest flexion at full depth (each)
    lean: tuple[float, float] = (0.7, 1.3)  #: a subject's factor on the trunk's lean
    stance_deg: tuple[float, float] = (4.0, 18.0)  #: hip abduction, degrees (stance width)
    toe_out_deg: tuple[float, float] = (0.0, 20.0)  #: hip external rotation, degrees (toes out)
    pause_probability: float = 0.5  #: chance of a pause in the descent, and again in the ascent
    pause_s: tuple[float, float] = (0.15, 0.6)  #: seconds a pause lasts
    head_deg: float = 30.0  #: degrees of head motion unrelated to the squat (amplitude)
    hand_deg: float = 70.0  #: degrees of hand (wrist) motion unrelated to the squat (amplitude)
    sway_deg: float = 1.5  #: degrees of postural sway of every joint (amplitude)
    noise_deg: float = 0.7  #: sensor noise, degrees (sd of a rotation per joint, frame)
    sign_flip_probability: float = 0.3  #: chance a joint's quaternions flip sign in places
    gap_probability: float = 0.25  #: chance of an occlusion gap (missing frames) in a recording
    gap_frames: tuple[int, int] = (3, 12)  #: frames an occlusion gap lasts
    max_gap: int = 30  #: longest gap (frames) that is filled by interpolation
    incorrect_reps: int = 2  #: incorrect repetitions per subject (correctness incorrect or both)
    shallow_share: tuple[float, float] = (0.35, 0.6)  #: too shallow: share of own depth
    valgus_deg: tuple[float, float] = (15.0, 30.0)  #: knees cave in: thigh adduction, deg
    heel_lift_deg: tuple[float, float] = (20.0, 35.0)  #: heels lift: plantarflexion, deg
    trunk_forward_deg: tuple[float, float] = (20.0, 35.0)  #: trunk falls forward: degrees at depth

    def check(self) -> None:
        if not 1 <= self.n_subjects <= 10_000:
            raise ValueError(f"n_subjects: must be in [1, 10000], got {self.n_subjects}")
        if not self.n_subjects <= self.n_recordings <= 100_000:
            raise ValueError(f"n_recordings: {self.n_recordings} is fewer than n_subjects "
                             f"{self.n_subjects} or more than 100000")
        if not 1 <= self.frame_rate <= 1000:
            raise ValueError(f"frame_rate: must be in [1, 1000] Hz, got {self.frame_rate}")
        if self.seed == 0:
            raise ValueError("seed: must be a non-zero integer (0 means 'from the clock')")
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, tuple) and (len(v) != 2 or v[0] > v[1] or v[0] < 0):
                raise ValueError(f"{f.name}: expected [low, high] with 0 <= low <= high, got "
                                 f"{list(v)}")
            if isinstance(v, float) and v < 0:
                raise ValueError(f"{f.name}: must be >= 0, got {v}")
        for name in ("preparation_s", "down_s", "bottom_s", "up_s", "wrapup_s", "pause_s"):
            if getattr(self, name)[1] > 60:
                raise ValueError(f"{name}: at most 60 s, got {list(getattr(self, name))}")
        if not 0 < self.tempo[0]:
            raise ValueError(f"tempo: factors must be > 0, got {list(self.tempo)}")
        for name in ("pause_probability", "sign_flip_probability", "gap_probability",
                     "rep_jitter", "depth_jitter"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name}: must be in [0, 1], got {getattr(self, name)}")
        if not 0 <= self.incorrect_reps <= 100:
            raise ValueError(f"incorrect_reps: must be in [0, 100], got {self.incorrect_reps}")
        if not 0 <= self.max_gap <= 10_000:
            raise ValueError(f"max_gap: must be in [0, 10000] frames, got {self.max_gap}")
        if self.gap_frames[1] > 10_000:
            raise ValueError(f"gap_frames: at most 10000 frames, got {list(self.gap_frames)}")
        if not self.shallow_share[1] <= 1:
            raise ValueError(f"shallow_share: must lie in [0, 1], got "
                             f"{list(self.shallow_share)}")

    def faults(self) -> list[str]:
        """The enabled faults (severity range not (0, 0))."""
        return [name for name, (knob, _) in FAULTS.items() if max(getattr(self, knob)) > 0]



def _minjerk(u):
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def _warp_with_pause(u, pause_at, pause_len):
    """Progress through a segment (0..1 over its time u) that stands still for `pause_len`
    (share of the segment) from `pause_at` on."""
    if pause_len <= 0:
        return u
    move = 1.0 - pause_len
    return np.where(u < pause_at * move, u / move,
                    np.where(u < pause_at * move + pause_len, pause_at,
                             (u - pause_len) / move))


def _smooth_noise(rng, t, amplitude, n_waves=3, freq=(0.2, 1.2)):
    """Smooth random signal: a sum of sines with random frequency and phase."""
    out = np.zeros_like(t)
    for _ in range(n_waves):
        f = rng.uniform(*freq)
        out += np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) * rng.uniform(0.3, 1.0)
    return amplitude * out / n_waves * 1.5  # about +-amplitude at the extremes


@dataclass(frozen=True)
class _Subject:
    tempo: float
    depth: float
    lean: float
    stance: float
    toe_out: float
    arms: str


def _draw_subject(rng, cfg: SquatConfig) -> _Subject:
    return _Subject(
        tempo=rng.uniform(*cfg.tempo), depth=rng.uniform(*cfg.depth),
        lean=rng.uniform(*cfg.lean), stance=rng.uniform(*cfg.stance_deg),
        toe_out=rng.uniform(*cfg.toe_out_deg), arms=ARM_STYLES[rng.integers(len(ARM_STYLES))],
    )


def _timeline(rng, cfg: SquatConfig, subj: _Subject):
    """Per frame: segment index, squat depth share s in [0, 1], and the action clock."""
    ranges = (cfg.preparation_s, cfg.down_s, cfg.bottom_s, cfg.up_s, cfg.wrapup_s)
    segs, depth_s, clock = [], [], []
    for k, (lo, hi) in enumerate(ranges):
        dur = rng.uniform(lo, hi) * subj.tempo * max(0.5, 1 + cfg.rep_jitter * rng.normal())
        pause = 0.0
        if k in (1, 3) and rng.random() < cfg.pause_probability:
            p_len = rng.uniform(*cfg.pause_s) * subj.tempo
            pause = p_len / (dur + p_len)
            dur += p_len
        n = max(2, int(round(dur * cfg.frame_rate)))
        u = (np.arange(n) + 0.5) / n
        w = _warp_with_pause(u, rng.uniform(0.25, 0.75), pause)
        if k == 0:
            s = np.zeros(n)
        elif k == 1:
            s = _minjerk(w)
        elif k == 2:
            s = 1.0 - 0.03 * np.sin(np.pi * u) ** 2
        elif k == 3:
            s = 1.0 - _minjerk(w)
        else:
            s = np.zeros(n)
        segs.append(np.full(n, k))
        depth_s.append(s)
        clock.append((k + w) / len(ranges))
    return np.concatenate(segs), np.concatenate(depth_s), np.concatenate(clock)


def _rot(flex=0.0, abd=0.0, twist=0.0):
    """Local joint rotation: flexion about x, then abduction about z, twist about y."""
    return Rotation.from_euler("XZY", np.column_stack(np.broadcast_arrays(flex, abd, twist)),
                               degrees=True)


def _joint_rotations(rng, cfg: SquatConfig, subj: _Subject, s, depth, t,
                     fault: tuple[str, float] | None = None):
    """(T, 19, 4) clean local rotations for a depth-share trajectory `s`; `fault` is
    (name, severity) of an incorrect squat (the severity grows with the descent)."""
    sway = {j: [_smooth_noise(rng, t, cfg.sway_deg) for _ in range(3)] for j in JOINTS}
    d = depth * s
    lean = subj.lean
    # arms: how far raised (forward style raises them with the descent)
    raise_arm = np.clip(s / 0.3, 0, 1)
    ang: dict[str, tuple] = {
        "hips": (cfg.pelvis_tilt_deg * lean * d, 0.0, 0.0),
        "spine": (cfg.spine_deg * lean * d, 0.0, 0.0),
        "chest": (cfg.spine_deg * lean * d, 0.0, 0.0),
        "neck": (-0.5 * cfg.spine_deg * lean * d, 0.0, 0.0),
        "head": (_smooth_noise(rng, t, cfg.head_deg), 0.0, _smooth_noise(rng, t, cfg.head_deg)),
        "l_thigh": (cfg.hip_deg * d, subj.stance + 4 * d, -subj.toe_out),
        "r_thigh": (cfg.hip_deg * d, -subj.stance - 4 * d, subj.toe_out),
        "l_shin": (-cfg.knee_deg * d, 0.0, 0.0),
        "r_shin": (-cfg.knee_deg * d, 0.0, 0.0),
        "l_foot": (cfg.ankle_deg * d - 0.3 * cfg.ankle_deg * d, 0.0, 0.0),
        "r_foot": (cfg.ankle_deg * d - 0.3 * cfg.ankle_deg * d, 0.0, 0.0),
    }
    for side, sign in (("l", 1.0), ("r", -1.0)):
        if subj.arms == "forward":
            shoulder, upper, fore = (0.0, 0.0, 0.0), (-85.0 * raise_arm, 0.0, 0.0), (
                -10.0 * raise_arm, 0.0, 0.0)
        elif subj.arms == "crossed":
            shoulder, upper, fore = (0.0, 0.0, 0.0), (-90.0, sign * -35.0, 0.0), (
                -110.0, 0.0, sign * 20.0)
        else:  # hands on the hips
            shoulder, upper, fore = (0.0, 0.0, 0.0), (0.0, sign * 35.0, sign * 20.0), (
                -100.0, 0.0, 0.0)
        ang[f"{side}_shoulder"] = shoulder
        ang[f"{side}_upper_arm"] = upper
        ang[f"{side}_forearm"] = fore
        ang[f"{side}_hand"] = (_smooth_noise(rng, t, cfg.hand_deg),
                               _smooth_noise(rng, t, 0.5 * cfg.hand_deg),
                               _smooth_noise(rng, t, cfg.hand_deg))
    if fault is not None:
        _add_fault(ang, fault, s)
    out = np.empty((len(t), len(JOINTS), 4))
    for k, name in enumerate(JOINTS):
        flex, abd, twist = (np.broadcast_to(np.asarray(a, float), t.shape) for a in ang[name])
        sw = sway[name]
        out[:, k] = to_wxyz(_rot(flex + sw[0], abd + sw[1], twist + sw[2]))
    return out


def _add_fault(ang: dict, fault: tuple[str, float], s) -> None:
    """Change the joint angles of a squat the way `fault` does (not 'shallow', which is a
    smaller depth); `s` is the descent's progress (0 standing, 1 at the bottom)."""
    name, v = fault

    def add(joint, flex=0.0, abd=0.0, twist=0.0):
        f, a, w = ang[joint]
        ang[joint] = (np.add(f, flex * s), np.add(a, abd * s), np.add(w, twist * s))

    if name == "knee_valgus":  # thighs adduct and turn in, shins follow a little
        add("l_thigh", abd=-v, twist=0.4 * v)
        add("r_thigh", abd=v, twist=-0.4 * v)
        add("l_shin", abd=-0.3 * v)
        add("r_shin", abd=0.3 * v)
    elif name == "heel_lift":  # plantarflexion instead of dorsiflexion, knees go forward
        for side in "lr":
            add(f"{side}_foot", flex=-v)
            add(f"{side}_shin", flex=-0.3 * v)
    elif name == "trunk_forward":  # the pelvis tilts and the spine folds further
        add("hips", flex=v)
        add("spine", flex=0.5 * v)
        add("chest", flex=0.3 * v)


def _corrupt(rng, cfg: SquatConfig, q):
    """Sensor noise, sign flips and occlusion gaps, as a capture system delivers them."""
    n, k, _ = q.shape
    noise = Rotation.from_rotvec(rng.normal(scale=np.radians(cfg.noise_deg), size=(n * k, 3)))
    clean = Rotation.from_quat(np.concatenate([q[..., 1:], q[..., :1]], axis=-1).reshape(-1, 4))
    q = to_wxyz(clean * noise).reshape(n, k, 4)
    for j in range(k):
        if rng.random() < cfg.sign_flip_probability:
            for _ in range(rng.integers(1, 4)):
                a = rng.integers(0, n)
                q[a:a + rng.integers(5, max(6, n // 3)), j] *= -1
    if rng.random() < cfg.gap_probability:
        j = rng.integers(k)
        length = rng.integers(cfg.gap_frames[0], cfg.gap_frames[1] + 1)
        a = rng.integers(1, max(2, n - length - 1))
        q[a:a + length, j] = np.nan
    return q


def generate_raw(cfg: SquatConfig | None = None):
    """Yield (recording id, subject, rotations with NaN gaps, segments, truth)."""
    for rid, subject, q, seg, clock, _ in _generate_raw(cfg, False):
        yield rid, subject, q, seg, clock


def _generate_raw(cfg: SquatConfig | None, incorrect: bool):
    """(id, subject, rotations with gaps, segments, truth, fault) of the correct squats, or
    of the incorrect ones (fault = (name, severity))."""
    cfg = cfg or SquatConfig()
    cfg.validated()
    rng = np.random.default_rng(cfg.seed)
    subjects = [_draw_subject(rng, cfg) for _ in range(cfg.n_subjects)]
    if incorrect:
        yield from _incorrect(cfg, subjects)
        return
    reps = np.ones(cfg.n_subjects, dtype=int)
    extra = cfg.n_recordings - cfg.n_subjects
    while extra > 0:
        take = rng.choice(cfg.n_subjects, size=min(extra, cfg.n_subjects), replace=False)
        reps[take] += 1
        extra -= take.size
    for si, subj in enumerate(subjects):
        for rep in range(reps[si]):
            seg, s, clock = _timeline(rng, cfg, subj)
            t = np.arange(seg.size) / cfg.frame_rate
            depth = subj.depth * max(0.3, 1 + cfg.depth_jitter * rng.normal())
            q = _joint_rotations(rng, cfg, subj, s, min(depth, 1.0), t)
            yield f"s{si + 1:02d}_r{rep + 1:02d}", f"s{si + 1:02d}", _corrupt(rng, cfg, q), \
                seg, clock, None


def _incorrect(cfg: SquatConfig, subjects):
    faults = cfg.faults()
    if not faults:
        raise ValueError("synth: every fault's severity range is [0, 0]; no incorrect "
                         "squats to make")
    rng = np.random.default_rng([cfg.seed, 2])  # a stream apart from the correct squats'
    for si, subj in enumerate(subjects):
        first = rng.integers(len(faults))
        for rep in range(cfg.incorrect_reps):
            name = faults[(first + rep) % len(faults)]
            severity = float(rng.uniform(*getattr(cfg, FAULTS[name][0])))
            seg, s, clock = _timeline(rng, cfg, subj)
            t = np.arange(seg.size) / cfg.frame_rate
            depth = subj.depth * max(0.3, 1 + cfg.depth_jitter * rng.normal())
            if name == "shallow":
                depth *= severity
            q = _joint_rotations(rng, cfg, subj, s, min(depth, 1.0), t,
                                 None if name == "shallow" else (name, severity))
            yield f"s{si + 1:02d}_i{rep + 1:02d}", f"s{si + 1:02d}", _corrupt(rng, cfg, q), \
                seg, clock, (name, severity)


def fault_of(recording) -> str:
    """The fault of a synthetic incorrect squat ('' for a correct one), from its source."""
    for part in str(recording.source).split():
        if part.startswith("fault="):
            return part[len("fault="):]
    return ""


def generate(cfg: SquatConfig | None = None, progress=None,
             correctness: str = "correct") -> Dataset:
    """The synthetic squat data set, gaps filled, ready for the study.

    `correctness`: ``correct`` (the default data set), ``incorrect`` (the same subjects'
    faulty squats, see the module docstring) or ``both``; every recording says which in
    `Recording.correct` (left None for the plain default, which makes no such claim).
    """
    cfg = cfg or SquatConfig()
    if correctness not in ("correct", "incorrect", "both"):
        raise ValueError(f"correctness: must be correct, incorrect or both, got "
                         f"{correctness!r}")
    kinds = {"correct": [False], "incorrect": [True], "both": [False, True]}[correctness]
    total = sum(cfg.n_subjects * cfg.incorrect_reps if inc else cfg.n_recordings
                for inc in kinds)
    recs = []
    for inc in kinds:
        for rid, subject, q, seg, clock, fault in _generate_raw(cfg, inc):
            filled, _ = fill_gaps(q, cfg.max_gap, rid)
            filled /= np.linalg.norm(filled, axis=-1, keepdims=True)
            # the root relative to its (measured) pose at the start, as ingestion does
            filled[:, 0] = relative_to_first(filled[:, 0])
            source = f"wooedtw.data.synth seed={cfg.seed}"
            if fault is not None:
                source += f" fault={fault[0]} severity={fault[1]:.3g}"
            label = None if correctness == "correct" else fault is None
            recs.append(Recording(rid, filled, seg, subject, cfg.frame_rate, source, clock,
                                  correct=label))
            if progress is not None:
                progress(len(recs), total)
    return Dataset("squat", JOINTS, SQUAT_SEGMENTS, tuple(recs),
                   reflection=stated_reflection("synthetic", JOINTS))
