"""A repetition beside its reference, replayed under the online alignment as it unfolds.

Three stick figures per frame (the paper's supplementary video, for any recording): the
repetition, the reference frame OE-DTW matches to it now (plain recursion, uniform
weights) and the one WOOE-DTW matches (path-length weighting, the fold's CMA-ES weights).
Bones of joints that depart from WOOE-DTW's matched reference frame by more than
`deviation_deg` (rest-relative rotations, joints with at least a quarter of the mean
weight) are drawn red. Written as a GIF with Pillow (a matplotlib dependency).

Stick figures come from the UI-PRMD marker positions (Plug-in Gait markers, side view) or
from forward kinematics of the synthetic skeleton (`SKELETON_OFFSETS`). The generator turns
the legs' flexion about -x where the trunk's is about +x (any sign serves the alignment),
so the figure reflects the leg rotations through the sagittal plane to bend the knees
forward, as people do.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import atomic_write
from ..data.readers.uiprmd import (
    UIPRMD_SEGMENTS,
    _child,
    _position_file,
    _read_table,
    angle_frames,
    uiprmd_folder,
)
from ..data.recording import load
from ..data.rotations import angle_deg, from_wxyz
from ..data.segmenting import PLUGIN_GAIT_MARKERS
from ..data.skeleton import JOINTS, SQUAT_SKELETON
from ..dtw.online import OnlineAligner
from ..live.repetition_features import from_early_rest
from ..live.template import relative
from .layout import Results, read_folds

#: Synthetic skeleton: offset of each joint from its parent in the parent's frame (m;
#: x to the subject's right, y up, z forward); the hips sit 1 m above the floor.
SKELETON_OFFSETS = {
    "hips": (0.0, 1.0, 0.0), "spine": (0.0, 0.10, 0.0), "chest": (0.0, 0.20, 0.0),
    "neck": (0.0, 0.25, 0.0), "head": (0.0, 0.10, 0.0),
    "l_shoulder": (-0.04, 0.20, 0.0), "l_upper_arm": (-0.15, 0.0, 0.0),
    "l_forearm": (0.0, -0.28, 0.0), "l_hand": (0.0, -0.25, 0.0),
    "r_shoulder": (0.04, 0.20, 0.0), "r_upper_arm": (0.15, 0.0, 0.0),
    "r_forearm": (0.0, -0.28, 0.0), "r_hand": (0.0, -0.25, 0.0),
    "l_thigh": (-0.10, 0.0, 0.0), "l_shin": (0.0, -0.43, 0.0), "l_foot": (0.0, -0.43, 0.0),
    "r_thigh": (0.10, 0.0, 0.0), "r_shin": (0.0, -0.43, 0.0), "r_foot": (0.0, -0.43, 0.0),
}
#: End points below the leaves (head top, hand and toe tips), in the leaf's frame.
SKELETON_ENDS = {"head": (0.0, 0.15, 0.0), "l_hand": (0.0, -0.08, 0.0),
                 "r_hand": (0.0, -0.08, 0.0), "l_foot": (0.0, -0.06, 0.15),
                 "r_foot": (0.0, -0.06, 0.15)}

#: UI-PRMD stick figure: points as means of Plug-in Gait markers, bones between points,
#: and the angle segments whose deviation colours each bone.
UIPRMD_POINTS = {
    "HEAD": ("LFHD", "RFHD", "LBHD", "RBHD"), "C7": ("C7",), "PELV": ("LASI", "RASI", "LPSI",
                                                                     "RPSI"),
    "LSHO": ("LSHO",), "RSHO": ("RSHO",), "LELB": ("LELB",), "RELB": ("RELB",),
    "LWR": ("LWRA", "LWRB"), "RWR": ("RWRA", "RWRB"), "LFIN": ("LFIN",), "RFIN": ("RFIN",),
    "LHIP": ("LASI", "LPSI"), "RHIP": ("RASI", "RPSI"), "LKNE": ("LKNE",), "RKNE": ("RKNE",),
    "LANK": ("LANK",), "RANK": ("RANK",), "LHEE": ("LHEE",), "RHEE": ("RHEE",),
    "LTOE": ("LTOE",), "RTOE": ("RTOE",),
}
UIPRMD_BONES = (
    ("HEAD", "C7", ("Head", "Left neck")), ("C7", "PELV", ("Thorax", "Right thorax")),
    ("C7", "LSHO", ("Left clavicle",)), ("C7", "RSHO", ("Right clavicle",)),
    ("LSHO", "LELB", ()), ("RSHO", "RELB", ()),
    ("LELB", "LWR", ("Left radius",)), ("RELB", "RWR", ("Right radius",)),
    ("LWR", "LFIN", ("Left wrist",)), ("RWR", "RFIN", ("Right wrist",)),
    ("LHIP", "RHIP", ("Pelvis",)),
    ("LHIP", "LKNE", ("Left femur",)), ("RHIP", "RKNE", ("Right femur",)),
    ("LKNE", "LANK", ("Left knee", "Left tibia")), ("RKNE", "RANK", ("Right knee",
                                                                     "Right tibia")),
    ("LANK", "LHEE", ("Left foot",)), ("RANK", "RHEE", ("Right foot",)),
    ("LHEE", "LTOE", ("Left foot",)), ("RHEE", "RTOE", ("Right foot",)),
    ("LANK", "LTOE", ("Left foot",)), ("RANK", "RTOE", ("Right foot",)),
)


@dataclass(frozen=True)
class Figure:
    """Stick-figure points (T, P, 3) and the bones: (point a, point b, joint names whose
    deviation colours the bone); which axis of the points is up, forward and lateral."""

    points: np.ndarray
    bones: tuple[tuple[int, int, tuple[str, ...]], ...]
    up: int = 1
    forward: int = 2
    lateral: int = 0

    def plane(self) -> str:
        """The view that shows the movement: 'front' where the points move further
        sideways than forward and back (a side lunge, an abduction), else 'side'."""
        with np.errstate(all="ignore"):
            span = np.nanpercentile(self.points, 95, axis=0) - np.nanpercentile(
                self.points, 5, axis=0)
        return "front" if np.nansum(span[:, self.lateral]) > np.nansum(
            span[:, self.forward]) else "side"

    def view(self, name: str) -> np.ndarray:
        """Points (T, P, 2) seen from the side (forward, up) or the front (lateral, up),
        the horizontal axis centred on the figure's first frame (people stand anywhere in
        a lab, and the panels share their scale)."""
        across = {"side": self.forward, "front": self.lateral}[name]
        pts = self.points[..., [across, self.up]].copy()
        pts[..., 0] -= np.nanmean(pts[0, :, 0])
        return pts


VIEWS = ("auto", "side", "front", "both")


def synthetic_figure(rotations: np.ndarray, joint_names) -> Figure:
    """Forward kinematics of the synthetic skeleton (x lateral, y up, z forward)."""
    names = list(joint_names)
    t = rotations.shape[0]
    world, pos = {}, {}
    legs = ("thigh", "shin", "foot")
    for name, par in SQUAT_SKELETON:
        r = rotations[:, names.index(name)]
        q = from_wxyz(r * [1.0, -1.0, -1.0, 1.0] if name.endswith(legs) else r)
        off = np.asarray(SKELETON_OFFSETS[name])
        if par is None:
            world[name], pos[name] = q, np.tile(off, (t, 1))
        else:
            world[name] = world[par] * q
            pos[name] = pos[par] + world[par].apply(off)
    points = [pos[n] for n, _ in SQUAT_SKELETON]
    labels = [n for n, _ in SQUAT_SKELETON]
    bones = []
    for name, par in SQUAT_SKELETON:
        if par is not None:  # the bone from the parent is turned by the parent's joint
            bones.append((labels.index(par), labels.index(name), (par,)))
    for leaf, off in SKELETON_ENDS.items():
        points.append(pos[leaf] + world[leaf].apply(np.asarray(off)))
        bones.append((labels.index(leaf), len(points) - 1, (leaf,)))
    return Figure(np.stack(points, axis=1), tuple(bones), up=1, forward=2, lateral=0)


def uiprmd_figure(positions: np.ndarray, marker_names) -> Figure:
    """The UI-PRMD stick figure from marker positions (T, 39, 3), turned about the
    vertical (z) so that the hips' left-right line of the first frame is x and forward y
    (people face any way in the lab, and turn the shoulders in a lunge)."""
    names = list(marker_names)
    pts = np.stack([positions[:, [names.index(m) for m in ms]].mean(axis=1)
                    for ms in UIPRMD_POINTS.values()], axis=1)
    keys = list(UIPRMD_POINTS)
    lat = np.nanmean(pts[:5, keys.index("RHIP"), :2] - pts[:5, keys.index("LHIP"), :2], axis=0)
    a = -np.arctan2(lat[1], lat[0])
    turn = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0],
                     [0.0, 0.0, 1.0]])
    bones = tuple((keys.index(a), keys.index(b), j) for a, b, j in UIPRMD_BONES)
    return Figure(pts @ turn.T, bones, up=2, forward=1, lateral=0)


def uiprmd_positions(root, recording, joint_names) -> np.ndarray:
    """The marker positions of a UI-PRMD recording, trimmed to its angle frames (the
    reader drops leading and trailing all-zero angle rows)."""
    incorrect = recording.id.endswith("_inc")
    sensor = uiprmd_folder(root, incorrect=incorrect)
    angles = _child(sensor, "angles") / recording.source
    raw = _read_table(angles, 117).reshape(-1, 39, 3)
    pos = _read_table(_position_file(_child(sensor, "positions") or sensor / "positions",
                                     angles), 117).reshape(-1, 39, 3)
    pos = pos[angle_frames(raw, [UIPRMD_SEGMENTS.index(j) for j in joint_names], angles)]
    if len(pos) != recording.n_frames:
        raise ValueError(f"{angles}: {len(pos)} position frames for {recording.n_frames} "
                         "angle frames")
    return np.where(pos == 0, np.nan, pos)  # zero-filled markers are missing


def deviating(frames, reference, matched, weights, deviation_deg) -> np.ndarray:
    """(T, K) bool: joints whose rest-relative rotation departs from the matched
    reference frame's by more than `deviation_deg` (joints with little weight never)."""
    angle = angle_deg(relative(from_early_rest(reference)[matched], from_early_rest(frames)))
    w = np.asarray(weights, dtype=float)
    return (angle > deviation_deg) & (w >= 0.25 * w.mean())[None, :]


def estimates(frames, reference, weights, path_weighting: bool) -> np.ndarray:
    """The reference frame the online aligner matches to each input frame, as it goes."""
    al = OnlineAligner(reference, weights, path_weighting=path_weighting)
    return np.array([al.push(f) for f in frames])


def check_animation(fps: float = 20.0, deviation_deg: float = 20.0, view: str = "auto"
                    ) -> None:
    """ValueError naming the option of a GIF's frame rate, deviation or view out of range."""
    if not (np.isfinite(fps) and 0 < fps <= 100):
        raise ValueError(f"--fps: must be in (0, 100] frames per second, got {fps:g}")
    if not (np.isfinite(deviation_deg) and 0 < deviation_deg <= 180):
        raise ValueError(f"--deviation: must be in (0, 180] degrees, got {deviation_deg:g}")
    if view not in VIEWS:
        raise ValueError(f"--view: must be one of {', '.join(VIEWS)}, got {view!r}")


def animate(frames, reference, weights, segments, segment_names, joint_names, fig_in: Figure,
            fig_ref: Figure, out, *, title: str = "", caption: str = "",
            frame_rate: float = 100.0, fps: float = 20.0, deviation_deg: float = 20.0,
            view: str = "auto") -> Path:
    """Write the three-panel GIF (see the module docstring) to `out`, atomically: seen
    from the side, the front (`view`; 'auto' from the plane the repetition moves in,
    `Figure.plane`) or both (two rows); `caption` (the verdict and the first feedback
    line) under the panels."""
    check_animation(fps, deviation_deg, view)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    oe = estimates(frames, reference, np.ones(len(joint_names)), False)
    wooe = estimates(frames, reference, weights, True)
    off = deviating(frames, reference, wooe, weights, deviation_deg)
    names = list(joint_names)
    step = max(1, int(round(frame_rate / fps)))
    shown = np.arange(0, len(frames), step)
    views = ["side", "front"] if view == "both" else [fig_in.plane() if view == "auto"
                                                      else view]
    fig, axes = plt.subplots(len(views), 3, figsize=(10.5, 3.6 * len(views) + 0.6),
                             squeeze=False)
    panels, lines = [], []
    for row, v in enumerate(views):
        p_in, p_ref = fig_in.view(v), fig_ref.view(v)
        both = np.concatenate([p_in.reshape(-1, 2), p_ref.reshape(-1, 2)])
        lo, hi = np.nanmin(both, axis=0), np.nanmax(both, axis=0)
        pad = 0.08 * (hi - lo).max()
        for ax, pts, bones, est, label in (
                (axes[row, 0], p_in, fig_in.bones, None, "this repetition"),
                (axes[row, 1], p_ref, fig_ref.bones, oe, "reference, OE-DTW"),
                (axes[row, 2], p_ref, fig_ref.bones, wooe, "reference, WOOE-DTW")):
            ax.set(xlim=(lo[0] - pad, hi[0] + pad), ylim=(lo[1] - pad, hi[1] + pad),
                   aspect="equal", xticks=[], yticks=[])
            ax.set_ylabel(f"{v} view" if ax is axes[row, 0] else "", fontsize=8)
            panels.append((ax, pts, bones, est, label))
            lines.append([ax.plot([], [], lw=2.5, solid_capstyle="round")[0]
                          for _ in bones])
    heads = [ax.set_title("") for ax, *_ in panels]
    fig.suptitle(title, fontsize=9)
    if caption:
        fig.text(0.5, 0.02, caption, ha="center", va="bottom", fontsize=9, wrap=True)
    fig.subplots_adjust(top=1 - 0.7 / fig.get_figheight(),
                        bottom=0.5 / fig.get_figheight() if caption else 0.02)

    def draw(n):
        i = shown[n]
        for (_, pts, bones, est, label), ls, head in zip(panels, lines, heads, strict=True):
            k = i if est is None else est[i]
            for (a, b, joints), line in zip(bones, ls, strict=True):
                line.set_data(pts[k, [a, b], 0], pts[k, [a, b], 1])
                red = est is None and any(j in names and off[i, names.index(j)]
                                          for j in joints)
                line.set_color("crimson" if red else "0.25")
            seg = segment_names[segments[k]] if est is not None else ""
            head.set_text(f"{label}\n{'frame ' + str(i) if est is None else 'reference frame '}"
                          f"{'' if est is None else k} {seg}")
            head.set_fontsize(8)
        return [x for ls in lines for x in ls] + heads

    anim = FuncAnimation(fig, draw, frames=len(shown), blit=False)
    try:
        return atomic_write(out, lambda tmp: anim.save(tmp, writer=PillowWriter(fps=fps),
                                                       dpi=72), suffix=".gif")
    finally:
        plt.close(fig)


def animate_recording(results, action: str, recording: str, out, uiprmd=None,
                      caption: str = "", **kwargs) -> Path:
    """`animate` one recording of a finished study (``results/<action>/dataset`` or
    ``incorrect``) against the reference and CMA-ES weights of the fold in which its
    subject was a test subject. UI-PRMD recordings need the data folder `uiprmd` for
    their marker positions."""
    check_animation(**{k: v for k, v in kwargs.items()
                       if k in ("fps", "deviation_deg", "view")})
    layout = Results(results)
    ok = load(layout.dataset(action))
    sets = [ok] + ([load(layout.incorrect(action))] if layout.incorrect(action).is_dir()
                   else [])
    rec = next((r for ds in sets for r in ds if r.id == recording), None)
    if rec is None:
        raise ValueError(f"{layout.action(action)}: no recording {recording!r}")
    folds = read_folds(layout.folds(action))
    mine = folds[folds.subject == rec.subject]
    if mine.empty:
        raise ValueError(f"{layout.folds(action)}: subject {rec.subject} is in no fold")
    k = int(mine.fold.iloc[0])
    files = layout.action_files(action, [k])
    ref_id, weights = files.reference_id(k, ok), files.fold_weights(k, ds=ok).values
    ref = ok[ref_id]
    if set(ok.joint_names) <= set(JOINTS):
        fig_in = synthetic_figure(rec.rotations, ok.joint_names)
        fig_ref = synthetic_figure(ref.rotations, ok.joint_names)
    else:
        if not set(ok.joint_names) <= set(UIPRMD_SEGMENTS):
            raise ValueError(f"{results / action}: stick figures need the Vicon markers or "
                             "the synthetic skeleton (the Kinect's positions are offsets "
                             "from parents the files do not name)")
        if uiprmd is None:
            raise ValueError("--uiprmd: the UI-PRMD folder is needed for marker positions")
        fig_in = uiprmd_figure(uiprmd_positions(uiprmd, rec, ok.joint_names),
                               PLUGIN_GAIT_MARKERS)
        fig_ref = uiprmd_figure(uiprmd_positions(uiprmd, ref, ok.joint_names),
                                PLUGIN_GAIT_MARKERS)
    verdict = {True: "correct", False: "incorrect", None: ""}[rec.correct]
    title = (f"{action} {rec.id} {verdict} against fold {k}'s reference {ref.id}; red: "
             f"joints more than {kwargs.get('deviation_deg', 20.0):g} deg from WOOE-DTW's match")
    return animate(rec.rotations, ref.rotations, weights, np.asarray(ref.segments),
                   ok.segment_names, ok.joint_names, fig_in, fig_ref, out, title=title,
                   caption=caption, frame_rate=rec.frame_rate, **kwargs)


def verdict_captions(results, assessed) -> dict[str, str]:
    """Per recording of the assessment study, the assessor's verdict and its first
    feedback line (``results/<assessed>/predictions.csv`` and ``feedback.csv``)."""
    folder = Path(results) / assessed
    pred = pd.read_csv(folder / "predictions.csv")
    pred = pred[pred["method"] == "assessor"]
    lines = pd.read_csv(folder / "feedback.csv")
    first = lines.sort_values("rank").groupby("recording")["text"].first()
    out = {}
    for row in pred.itertuples():
        judged = "correct" if bool(row.judged_correct) else "incorrect"
        text = first.get(row.recording, "")
        if text and judged == "correct":
            text = f"note: {text}"
        out[row.recording] = (f"judged {judged} (p incorrect {row.p_incorrect:.2f})"
                              + (f" - {text}" if text else ""))
    return out


def animate_sample(results, assessed, out, per_action: int = 2, uiprmd=None,
                   progress=None) -> list[Path]:
    """GIFs of the first `per_action` recordings per action in the assessment study's
    feedback-check sample (``results/<assessed>/figures/feedback.csv``), into `out`, each
    with its verdict and first feedback line."""
    sample = pd.read_csv(Path(results) / assessed / "figures" / "feedback.csv",
                         usecols=["action", "recording"]).drop_duplicates()
    captions = verdict_captions(results, assessed)
    written = []
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for action, g in sample.groupby("action", sort=False):
        for rid in list(g.recording)[:per_action]:
            written.append(animate_recording(results, action, rid, out / f"{rid}.gif", uiprmd,
                                             captions.get(rid, "")))
            if progress is not None:
                progress(f"animated {action} {rid}")
    return written
