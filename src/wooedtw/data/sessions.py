"""Continuous sessions with frame-level truth, strung together from segmented repetitions.

A **session** is what a live app receives: one stream in which a person stands, does sets
of repetitions of one or more exercises, pauses, and does the next set. It is built, for
one subject, from that subject's own recorded repetitions (UI-PRMD files or synthetic
squats), in sets and in a shuffled order, with idle stretches between them and smooth
transitions on the rotation group. Every frame carries its truth: action (or idle),
repetition id and segment.

Idle comes in two kinds: **still** (the person's own standing pose with a small sway) and
**restless** (smooth wandering between that person's standing poses, with slow
perturbations of the trunk and arms: shifting weight, turning, moving the arms), since
false alarms come from the restless kind. The standing poses are those of the action that
follows (UI-PRMD's standing pose differs between movements of one person by tens of
degrees in the head, thighs and forearms: its trials were captured separately).

What such a session shares with a real continuous recording: the person, their poses and
their repetitions, exactly as captured; idle that holds and wanders around their own
standing posture. What it does not: the real approach into and out of a repetition (the
recordings start and end near rest, the joins are interpolated over `transition_s`),
walking, talking, leaving the field of view, sensor drift over minutes, and the way people
tire or speed up within a set.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation, Slerp

from ..settings import Settings
from .files import folder_in_place, read_json
from .recording import Dataset
from .rotations import from_wxyz, to_wxyz

IDLE = -1  # action / repetition / segment code of idle frames


@dataclass(frozen=True)
class SessionConfig(Settings):
    """How sessions are strung together (every field is a config key of ``sessions``).

    Attributes
    ----------
    seed : int
        Seed of every random choice (order, set sizes, idle lengths and motion).
    sets_per_action : int
        Sets of each action per session; sets are shuffled.
    reps_per_set : (int, int)
        Smallest and largest number of repetitions in a set.
    idle_within_set_s, idle_between_sets_s : (float, float)
        Ranges of the idle stretches between repetitions of a set and between sets.
    lead_s : float
        Still idle at the start and the end of a session.
    transition_s : float
        Interpolation on the rotation group from one piece's last pose to the next one's
        first.
    restless_share : float
        Share of the idle stretches (other than the lead) that are restless.
    sway_deg : float
        Amplitude of the sway of still idle, per joint.
    restless_deg : float
        Amplitude of the slow perturbations of restless idle, trunk and arms.
    """

    section = "sessions.session"
    seed: int = 1
    sets_per_action: int = 2
    reps_per_set: tuple[int, int] = (2, 4)
    idle_within_set_s: tuple[float, float] = (0.5, 2.0)
    idle_between_sets_s: tuple[float, float] = (2.0, 5.0)
    lead_s: float = 2.0
    transition_s: float = 0.3
    restless_share: float = 0.5
    sway_deg: float = 1.0
    restless_deg: float = 12.0

    def check(self) -> None:
        if self.seed <= 0:
            raise ValueError(f"seed: must be a positive integer, got {self.seed}")
        if not 1 <= self.sets_per_action <= 50:
            raise ValueError(f"sets_per_action: must be in [1, 50], got {self.sets_per_action}")
        lo, hi = self.reps_per_set
        if not 1 <= lo <= hi <= 100:
            raise ValueError(f"reps_per_set: need 1 <= min <= max <= 100, got {[lo, hi]}")
        for name in ("idle_within_set_s", "idle_between_sets_s"):
            lo, hi = getattr(self, name)
            if not 0 < lo <= hi <= 600:
                raise ValueError(f"{name}: need 0 < min <= max <= 600 s, got {[lo, hi]}")
        if not 0 <= self.restless_share <= 1:
            raise ValueError(f"restless_share: must be in [0, 1], got {self.restless_share}")
        if not 0 <= self.transition_s <= 10:
            raise ValueError(f"transition_s: must be in [0, 10] s, got {self.transition_s}")
        if not 0 < self.lead_s <= 600:
            raise ValueError(f"lead_s: must be in (0, 600] s, got {self.lead_s}")
        if not 0 <= self.sway_deg <= 45:
            raise ValueError(f"sway_deg: must be in [0, 45] degrees, got {self.sway_deg}")
        if not 0 <= self.restless_deg <= 90:
            raise ValueError(f"restless_deg: must be in [0, 90] degrees, got "
                             f"{self.restless_deg}")


@dataclass(frozen=True)
class Session:
    """One continuous stream and its truth.

    Attributes
    ----------
    subject : str
    frames : ndarray, shape (T, K, 4)
        Joint rotations (unit quaternions), as the recordings hold them.
    frame_rate : float
    action : ndarray of int, shape (T,)
        Index into `actions`, or `IDLE`.
    repetition : ndarray of int, shape (T,)
        Repetition number within the session (0, 1, ...), or `IDLE`.
    segment : ndarray of int, shape (T,)
        Segment index within the action's segments, or `IDLE`.
    idle_kind : ndarray of str, shape (T,)
        'still', 'restless' or 'transition' for idle frames, '' in repetitions.
    actions : tuple of str
    recordings : tuple of str
        Recording id of each repetition, in order.
    correct : tuple of (bool or None)
        Whether each repetition was done right (`Recording.correct`; None where the data
        do not say).
    missing : ndarray of bool, shape (T, K), optional
        Joints the capture did not measure (`Recording.missing`: held at the nearest valid
        rotation in `frames`); `stream` sends them as NaN, as a live capture would.
    executions : tuple of str
        How each repetition was done where the data say so (`Recording.execution`).
    """

    subject: str
    frames: np.ndarray
    frame_rate: float
    action: np.ndarray
    repetition: np.ndarray
    segment: np.ndarray
    idle_kind: np.ndarray
    actions: tuple[str, ...]
    recordings: tuple[str, ...]
    correct: tuple = ()
    missing: np.ndarray | None = None
    executions: tuple = ()

    @property
    def n_frames(self) -> int:
        return int(self.frames.shape[0])

    def stream(self) -> np.ndarray:
        """The frames as a live capture sends them: NaN where a joint was not measured."""
        if self.missing is None or not self.missing.any():
            return self.frames
        return np.where(self.missing[..., None], np.nan, self.frames)

    def intervals(self) -> pd.DataFrame:
        """One row per true repetition: repetition, action, recording, first, last,
        correct, execution."""
        rows = []
        correct = self.correct or (None,) * len(self.recordings)
        kinds = self.executions or ("",) * len(self.recordings)
        for k, rid in enumerate(self.recordings):
            idx = np.flatnonzero(self.repetition == k)
            rows.append((k, self.actions[self.action[idx[0]]], rid, int(idx[0]), int(idx[-1]),
                         correct[k], kinds[k]))
        return pd.DataFrame(rows, columns=["repetition", "action", "recording", "first", "last",
                                           "correct", "execution"])

    def idle_intervals(self) -> list[tuple[int, int]]:
        """The runs of idle frames (first, last): before, between and after the
        repetitions."""
        idle = np.concatenate([[False], self.action == IDLE, [False]])
        edges = np.flatnonzero(np.diff(idle.astype(np.int8)))
        return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]

    def truth_table(self) -> pd.DataFrame:
        """Frame-level truth: frame, action (name or 'idle'), repetition, segment index."""
        names = np.array([*self.actions, "idle"], dtype=object)
        return pd.DataFrame({"frame": np.arange(self.n_frames),
                             "action": names[np.where(self.action < 0, len(self.actions),
                                                      self.action)],
                             "repetition": self.repetition, "segment": self.segment,
                             "idle_kind": self.idle_kind})


def _slerp(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """n frames (K, 4) strictly between poses a and b, per joint on the rotation group."""
    if n <= 0:
        return np.empty((0,) + a.shape)
    u = (np.arange(1, n + 1) / (n + 1))
    u = u * u * (3 - 2 * u)  # smooth start and stop
    out = np.empty((n,) + a.shape)
    for k in range(a.shape[0]):
        out[:, k] = to_wxyz(Slerp([0, 1], from_wxyz(np.stack([a[k], b[k]])))(u))
    return out


def _smooth_wander(rng, n: int, frame_rate: float, amplitude_deg: float, k: int,
                   period_s=(1.5, 5.0)) -> np.ndarray:
    """Slowly varying rotation vectors (n, k, 3) of about `amplitude_deg`: a few sines of
    random period and phase per joint and axis."""
    t = np.arange(n) / frame_rate
    out = np.zeros((n, k, 3))
    for _ in range(3):
        period = rng.uniform(*period_s, size=(k, 3))
        phase = rng.uniform(0, 2 * np.pi, size=(k, 3))
        amp = rng.normal(0, 1, size=(k, 3)) * np.radians(amplitude_deg) / np.sqrt(3)
        out += amp * np.sin(2 * np.pi * t[:, None, None] / period + phase)
    return out


def _idle(rng, poses: np.ndarray, n: int, frame_rate: float, kind: str, sway_deg: float,
          restless_deg: float, mobile: np.ndarray) -> np.ndarray:
    """n idle frames around a person's standing poses (P, K, 4)."""
    k = poses.shape[1]
    if kind == "still":
        base = np.repeat(poses[rng.integers(len(poses))][None], n, axis=0)
        wobble = _smooth_wander(rng, n, frame_rate, sway_deg, k, (0.8, 3.0))
    else:  # restless: wander between standing poses, perturb trunk and arms slowly
        hops = max(2, int(n / frame_rate / 1.5) + 1)
        keys = poses[rng.integers(len(poses), size=hops)]
        at = np.linspace(0, n - 1, hops)
        base = np.empty((n, k, 4))
        for j in range(k):
            base[:, j] = to_wxyz(Slerp(at, from_wxyz(keys[:, j]))(np.arange(n)))
        wobble = _smooth_wander(rng, n, frame_rate, sway_deg, k, (0.8, 3.0))
        wobble[:, mobile] += _smooth_wander(rng, n, frame_rate, restless_deg,
                                            int(mobile.sum()))
    out = np.empty((n, k, 4))
    for j in range(k):
        out[:, j] = to_wxyz(from_wxyz(base[:, j]) * Rotation.from_rotvec(wobble[:, j]))
    return out


def standing_poses(ds: Dataset, ids, first_segment: int = 0) -> np.ndarray:
    """Standing frames of some recordings: their first and last segments (at rest)."""
    poses = []
    last = len(ds.segment_names) - 1
    for rid in ids:
        r = ds[rid]
        at_rest = np.flatnonzero((r.segments == first_segment) | (r.segments == last))
        poses.append(r.rotations[at_rest[:: max(1, len(at_rest) // 8)]])
    return np.concatenate(poses)


def _mobile_joints(joint_names) -> np.ndarray:
    """Joints a restless person moves: trunk, neck, head, shoulders and arms."""
    words = ("thorax", "spine", "chest", "neck", "head", "clavicle", "shoulder", "arm",
             "radius", "humerus", "elbow", "wrist", "hand", "pelvis", "hips", "root")
    return np.array([any(w in j.lower() for w in words) for j in joint_names])


def make_session(datasets: dict[str, Dataset], subject: str,
                 cfg: SessionConfig | None = None) -> Session:
    """One session of `subject` from their repetitions in each action's data set.

    Parameters
    ----------
    datasets : dict of action name -> Dataset
        Data sets with the same joints and frame rate; the subject's recordings of each
        give the repetitions (each used at most once per session while there are enough).
    subject : str
    cfg : SessionConfig
        Seeded: the same config and subject give the same session.
    """
    cfg = cfg or SessionConfig()
    actions = tuple(datasets)
    if not actions:
        raise ValueError("datasets: no actions")
    first = datasets[actions[0]]
    for name, ds in datasets.items():
        if ds.joint_names != first.joint_names:
            raise ValueError(f"datasets: {name} has other joints than {actions[0]}")
    rates = {r.frame_rate for ds in datasets.values() for r in ds if r.subject == subject}
    if not rates:
        raise ValueError(f"subject {subject!r}: no recordings in any action")
    if len(rates) != 1:
        raise ValueError(f"subject {subject!r}: recordings have several frame rates {rates}")
    rate = rates.pop()
    seed = [cfg.seed, *(ord(c) for c in subject)]
    rng = np.random.default_rng(seed)
    reps = {a: [r.id for r in ds if r.subject == subject] for a, ds in datasets.items()}
    pools = {a: list(rng.permutation(ids)) for a, ids in reps.items() if ids}
    # a person stands the way the next exercise starts (UI-PRMD's standing pose differs by
    # movement, e.g. arms overhead for the squat): idle uses that action's standing poses
    poses = {a: standing_poses(datasets[a], ids) for a, ids in reps.items() if ids}
    mobile = _mobile_joints(first.joint_names)
    order = [a for a in pools for _ in range(cfg.sets_per_action)]
    order = [order[i] for i in rng.permutation(len(order))]
    pieces = []  # (frames, action, repetition, segment, idle_kind, missing)

    def idle(seconds, kind, action):
        n = max(1, int(round(seconds * rate)))
        q = _idle(rng, poses[action], n, rate, kind, cfg.sway_deg, cfg.restless_deg, mobile)
        pieces.append((q, IDLE, IDLE, np.full(n, IDLE), kind, None))

    def idle_kind():
        return "restless" if rng.random() < cfg.restless_share else "still"

    idle(cfg.lead_s, "still", order[0])
    recordings, correct, rep = [], [], 0
    for s, action in enumerate(order):
        if s > 0:
            idle(rng.uniform(*cfg.idle_between_sets_s), idle_kind(), action)
        for k in range(int(rng.integers(cfg.reps_per_set[0], cfg.reps_per_set[1] + 1))):
            if k > 0:
                idle(rng.uniform(*cfg.idle_within_set_s), idle_kind(), action)
            if not pools[action]:  # more repetitions than recordings: reuse, reshuffled
                pools[action] = list(rng.permutation(reps[action]))
            r = datasets[action][pools[action].pop()]
            pieces.append((r.rotations, actions.index(action), rep, r.segments, "",
                           r.missing))
            recordings.append(r.id)
            correct.append(r.correct)
            rep += 1
    idle(cfg.lead_s, "still", order[-1])
    # joins: interpolate from each piece's last pose to the next one's first
    n_tr = int(round(cfg.transition_s * rate))
    parts = {"frames": [], "action": [], "repetition": [], "segment": [], "idle_kind": [],
             "missing": []}
    k_joints = len(first.joint_names)
    for i, (q, a, rp, seg, kind, held) in enumerate(pieces):
        if i > 0 and n_tr:
            tr = _slerp(pieces[i - 1][0][-1], q[0], n_tr)
            parts["frames"].append(tr)
            parts["missing"].append(np.zeros((n_tr, k_joints), dtype=bool))
            for key, v in (("action", IDLE), ("repetition", IDLE), ("segment", IDLE),
                           ("idle_kind", "transition")):
                parts[key].append(np.full(n_tr, v, dtype=object if key == "idle_kind"
                                          else np.int64))
        n = len(q)
        parts["frames"].append(q)
        parts["action"].append(np.full(n, a, dtype=np.int64))
        parts["repetition"].append(np.full(n, rp, dtype=np.int64))
        parts["segment"].append(np.asarray(seg, dtype=np.int64))
        parts["idle_kind"].append(np.full(n, kind, dtype=object))
        parts["missing"].append(np.zeros((n, k_joints), dtype=bool) if held is None
                                else np.asarray(held, dtype=bool))
    frames = np.concatenate(parts["frames"])
    missing = np.concatenate(parts["missing"])
    frames /= np.linalg.norm(frames, axis=-1, keepdims=True)
    return Session(subject, frames, rate, np.concatenate(parts["action"]),
                   np.concatenate(parts["repetition"]), np.concatenate(parts["segment"]),
                   np.concatenate(parts["idle_kind"]).astype(str), actions,
                   tuple(recordings), tuple(correct), missing if missing.any() else None)


SESSION_FORMAT = "wooedtw-session"


def save_session(session: Session, folder) -> Path:
    """Write a session to `folder` atomically: ``session.npz`` (frames, truth per frame,
    missing joints), ``session.json`` (subject, frame rate, actions, repetitions, their
    correctness and execution types) and, for a reader, ``truth.csv`` and
    ``repetitions.csv``."""
    folder = Path(folder)
    with folder_in_place(folder) as tmp:
        arrays = {"frames": session.frames, "action": session.action,
                  "repetition": session.repetition, "segment": session.segment,
                  "idle_kind": np.asarray(session.idle_kind, dtype=str)}
        if session.missing is not None:
            arrays["missing"] = session.missing
        np.savez_compressed(tmp / "session.npz", **arrays)
        meta = {"format": SESSION_FORMAT, "version": 1, "subject": session.subject,
                "frame_rate": session.frame_rate, "actions": list(session.actions),
                "recordings": list(session.recordings),
                "correct": [None if c is None else bool(c) for c in session.correct],
                "executions": list(session.executions)}
        (tmp / "session.json").write_text(json.dumps(meta, indent=1) + "\n")
        session.truth_table().to_csv(tmp / "truth.csv", index=False)
        session.intervals().to_csv(tmp / "repetitions.csv", index=False)
    return folder


def load_session(folder) -> Session:
    """Read a session written by `save_session`; ValueError names the file and problem."""
    folder = Path(folder)
    meta = read_json(folder / "session.json", "session")
    if meta.get("format") != SESSION_FORMAT:
        raise ValueError(f"{folder / 'session.json'}: not a wooedtw session")
    try:
        with np.load(folder / "session.npz") as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise ValueError(f"{folder / 'session.npz'}: missing") from None
    except (ValueError, OSError, EOFError) as exc:
        raise ValueError(f"{folder / 'session.npz'}: unreadable ({exc})") from None
    try:
        return Session(str(meta["subject"]), arrays["frames"], float(meta["frame_rate"]),
                       arrays["action"], arrays["repetition"], arrays["segment"],
                       arrays["idle_kind"].astype(str), tuple(meta["actions"]),
                       tuple(meta["recordings"]), tuple(meta.get("correct") or ()),
                       arrays.get("missing"), tuple(meta.get("executions") or ()))
    except KeyError as exc:
        raise ValueError(f"{folder}: session without {exc}") from None
