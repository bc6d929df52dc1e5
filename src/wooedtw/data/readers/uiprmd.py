"""UI-PRMD in: its Vicon and Kinect recordings of ten rehabilitation movements.

`read_uiprmd` makes the data set of one movement (one repetition per file, segments from
a signal); `read_takes` gives the files as takes (`wooedtw.data.takes`) for the reader
interface. Raises ValueError naming the file and the problem.
"""

from __future__ import annotations

import gzip
import re
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ...settings import Settings
from ..channels import Channel, lift, rotation_channels
from ..info import movement_ranges
from ..mirroring import Reflection, stated_reflection
from ..recording import Dataset
from ..rotations import euler_to_wxyz, fill_missing, relative_to_first, runs
from ..segmenting import (
    PLUGIN_GAIT_MARKERS,
    PhaseRule,
    SegmentSignal,
    segment_read,
)
from ..skeleton import SQUAT_SEGMENTS
from ..takes import Take
from .base import DatasetSpec, Reader, ReadOptions, SourceFile, subject_of

__all__ = ["KINECT_18", "KINECT_JOINTS", "PLUGIN_GAIT_MARKERS", "PhaseRule",
           "SegmentSignal", "UIPRMD_19", "UIPRMD_SEGMENTS", "UIPRMDOptions", "read_uiprmd",
           "uiprmd_folder", "what_moves"]

# ---------------------------------------------------------------------------------------
# UI-PRMD

#: The 39 Vicon segments of the angle files, in column order (dataset paper, Table 2).
UIPRMD_SEGMENTS: tuple[str, ...] = (
    "Head", "Left head", "Right head", "Left neck", "Right neck", "Left clavicle",
    "Right clavicle", "Thorax", "Left thorax", "Right thorax", "Pelvis", "Left pelvis",
    "Right pelvis", "Left hip", "Right hip", "Left femur", "Right femur", "Left knee",
    "Right knee", "Left tibia", "Right tibia", "Left ankle", "Right ankle", "Left foot",
    "Right foot", "Left toe", "Right toe", "Left shoulder", "Right shoulder", "Left elbow",
    "Right elbow", "Left radius", "Right radius", "Left wrist", "Right wrist",
    "Left upperhand", "Right upperhand", "Left hand", "Right hand",
)
#: A default selection of 19 segments: no exact mirror copies (the angle files repeat
#: several triples, e.g. 'Left head'/'Right head'), no constant ones (the elbows).
UIPRMD_19: tuple[str, ...] = (
    "Pelvis", "Head", "Left neck", "Left clavicle", "Right clavicle", "Thorax",
    "Right thorax", "Left femur", "Right femur", "Left knee", "Right knee", "Left tibia",
    "Right tibia", "Left foot", "Right foot", "Left radius", "Right radius", "Left wrist",
    "Right wrist",
)
#: The 22 Kinect joints of UI-PRMD's Kinect files, in column order. The files carry no
#: names; these are read off the data (see the README's UI-PRMD section): joint 0's
#: position is absolute (cm, y up), every other joint's an offset from its parent; 1-5 go
#: up the spine to the head, 6-9 and 10-13 are the two arms (positive and negative x),
#: 14-17 and 18-21 the legs (the knee triples flex by 120-137 degrees in squats). Which
#: side is the subject's left is not known from the files; the pairs are consistent.
KINECT_JOINTS: tuple[str, ...] = (
    "Spine base", "Spine mid", "Spine shoulder", "Neck", "Head", "Head tip",
    "Left clavicle", "Left shoulder", "Left elbow", "Left wrist",
    "Right clavicle", "Right shoulder", "Right elbow", "Right wrist",
    "Left hip", "Left knee", "Left ankle", "Left foot",
    "Right hip", "Right knee", "Right ankle", "Right foot",
)
#: The default Kinect selection: every joint whose angles move (Neck, Head tip and the
#: feet hold constant triples in every file).
KINECT_18: tuple[str, ...] = tuple(j for j in KINECT_JOINTS
                                   if j not in ("Neck", "Head tip", "Left foot",
                                                "Right foot"))
#: Per sensor: angle / position columns' names, frame rate, default joints, and the
#: factor that turns its positions into mm.
SENSORS = {"vicon": (UIPRMD_SEGMENTS, PLUGIN_GAIT_MARKERS, 100.0, UIPRMD_19, 1.0),
           "kinect": (KINECT_JOINTS, KINECT_JOINTS, 30.0, KINECT_18, 10.0)}
UIPRMD_ACTIONS = {"m01": "deep squat", "m02": "hurdle step", "m03": "inline lunge",
                  "m04": "side lunge", "m05": "sit to stand",
                  "m06": "standing active straight leg raise",
                  "m07": "standing shoulder abduction", "m08": "standing shoulder extension",
                  "m09": "standing shoulder internal-external rotation",
                  "m10": "standing shoulder scaption"}
_NAME = re.compile(r"^(m\d\d)_(s\d\d)_(e\d\d)_angles(_inc)?\.txt(\.gz)?$")


def _read_table(path: Path, columns: int) -> np.ndarray:
    try:
        opener = gzip.open if path.suffix == ".gz" else open
        with opener(path, "rt") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except (OSError, EOFError, zlib.error) as exc:
        raise ValueError(f"{path}: unreadable ({exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not text ({exc.reason} at byte {exc.start})") from None
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        parts = line.split(",")
        if len(parts) != columns:
            raise ValueError(f"{path}: row {lineno} has {len(parts)} values, expected "
                             f"{columns}")
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            bad = next(p for p in parts if not _is_float(p))
            raise ValueError(f"{path}: row {lineno}: {bad.strip()!r} is not a number") from None
    if not rows:
        raise ValueError(f"{path}: no frames")
    return np.asarray(rows)


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class UIPRMDOptions:
    """How UI-PRMD files become a data set (every field is a config key).

    Angles: Vicon joint angles in degrees, each triple (Y, X, Z) applied as intrinsic
    rotations in that order ("YXZ" Cardan, as Vicon documents for joint angles); the root
    (first selected segment) is expressed relative to its first frame. All-zero angle rows
    (seen at the start of some files) count as missing: leading and trailing ones are
    trimmed, inner runs up to `max_gap` frames are interpolated. A single segment's triple
    of exact zeros is missing too (some files hold a joint zero-filled over long
    stretches): runs up to `max_gap` are interpolated, longer ones and ones at either end
    held at the nearest valid rotation and marked in `Recording.missing`.

    Correctness: ``correct`` reads the correct executions, ``incorrect`` UI-PRMD's
    incorrect ones (``Incorrect Segmented Movements`` or ``incorrect/``; ids end in
    ``_inc``), ``both`` the two into one data set; each recording says which in
    `Recording.correct`.

    Root height: with `root_height`, a last channel ``root height`` holds the height of
    the pelvis (the mean of LASI, RASI, LPSI, RPSI; the Kinect's spine base) as a vector
    (0, 0, mm) of scale 1000 (`wooedtw.data.channels`), what defines a squat, for the
    aligner and the monitor next to the rotations (a stream sends it by name, see
    `wooedtw.live.stream`); it mirrors unchanged.

    Segments: from `signal` (default: the pelvis height) by the event rule `phase_rule`.
    A recording whose signal gives no segments is refused; `min_share` is the share of
    recordings that must be segmented for the data set to be made without them (1.0:
    every one), and `report` (of `read_uiprmd`) hears of each one left out.
    """

    movement: str = "m01"
    joints: tuple[str, ...] = UIPRMD_19
    euler: str = "YXZ"
    frame_rate: float = 100.0
    max_gap: int = 30
    phase_rule: PhaseRule = field(default_factory=PhaseRule)
    segment_names: tuple[str, ...] = SQUAT_SEGMENTS
    signal: SegmentSignal = field(default_factory=lambda: SegmentSignal.preset("pelvis"))
    min_share: float = 1.0
    name: str = ""
    correctness: str = "correct"
    sensor: str = "vicon"
    root_height: bool = False

    def for_sensor(self) -> UIPRMDOptions:
        """The options with the sensor's defaults where the Vicon ones were left: Kinect
        joints (`KINECT_18`), 30 frames per second, and segments from the spine base's
        height (the Kinect's own position of the pelvis, joint 0)."""
        if self.sensor not in SENSORS:
            raise ValueError(f"sensor: must be one of {', '.join(SENSORS)}, got "
                             f"{self.sensor!r}")
        if self.sensor == "vicon":
            return self
        _, _, rate, joints, _ = SENSORS[self.sensor]
        return replace(
            self, joints=joints if self.joints == UIPRMD_19 else self.joints,
            frame_rate=rate if self.frame_rate == 100.0 else self.frame_rate,
            signal=(SegmentSignal.preset("spine base")
                    if self.signal == SegmentSignal.preset("pelvis") else self.signal))


CORRECTNESS = ("correct", "incorrect", "both")


def _child(folder: Path, name: str) -> Path | None:
    """`folder/name`, the name matched without regard to case (the data set's own folders
    are 'Segmented Movements/Vicon/Angles', ours 'vicon/angles')."""
    exact = folder / name
    if exact.is_dir():
        return exact
    if folder.is_dir():
        for p in folder.iterdir():
            if p.is_dir() and p.name.lower() == name.lower():
                return p
    return None


def uiprmd_folder(root: str | Path, sensor: str = "vicon", incorrect: bool = False) -> Path:
    """The folder holding one sensor's ``angles`` and ``positions`` folders.

    `root` may be laid out as UI-PRMD comes (``Segmented Movements/Vicon/Angles``,
    ``Incorrect Segmented Movements/Vicon/Angles``; `root` may also be the ``Segmented
    Movements`` folder itself) or in lower case (``vicon/angles``, ``incorrect/vicon/...``),
    or be the sensor folder.
    """
    root = Path(root)
    tops = (["Incorrect Segmented Movements", "incorrect"] if incorrect
            else ["Segmented Movements", "."])
    for top in tops:
        base = root if top == "." else _child(root, top)
        sensor_dir = base and _child(base, sensor)
        if sensor_dir and _child(sensor_dir, "angles"):
            return sensor_dir
    if not incorrect and _child(root, "angles"):
        return root
    what = "Incorrect Segmented Movements" if incorrect else "Segmented Movements"
    raise ValueError(f"{root}: no UI-PRMD {sensor} angles folder (expected '{what}/"
                     f"{sensor.title()}/Angles' or '{'incorrect/' if incorrect else ''}"
                     f"{sensor}/angles' below it)")


def _position_file(pos_dir: Path, angle_file: Path) -> Path:
    stem = angle_file.name.replace("_angles", "_positions")
    for name in (stem, stem[:-3] if stem.endswith(".gz") else stem + ".gz"):
        if (pos_dir / name).is_file():
            return pos_dir / name
    return pos_dir / stem  # missing: _read_table names it


def read_uiprmd(folder: str | Path, options: UIPRMDOptions | None = None,
                progress: Callable[[int, int], None] | None = None,
                report: Callable[[str], None] | None = None) -> Dataset:
    """Read the Vicon recordings of one movement from a UI-PRMD folder.

    Parameters
    ----------
    folder : path
        A UI-PRMD folder in either layout (see `uiprmd_folder`); files
        ``mMM_sSS_eEE_angles.txt`` or ``.txt.gz`` give subjects and repetitions.
    options : UIPRMDOptions
    progress : callable(done, total), optional
    report : callable(str), optional
        Told of every recording left out under `options.min_share`, one line each.

    Raises
    ------
    ValueError
        A file is missing or malformed, a name is unknown, or more recordings than
        `min_share` allows cannot be segmented: one line naming the action, a recording,
        the range its signal moved and the share of recordings affected.
    """
    opt = (options or UIPRMDOptions()).for_sensor()
    angle_names, marker_names, _, _, to_mm = SENSORS[opt.sensor]
    if opt.correctness not in CORRECTNESS:
        raise ValueError(f"correctness: must be one of {', '.join(CORRECTNESS)}, got "
                         f"{opt.correctness!r}")
    kinds = [False, True] if opt.correctness == "both" else [opt.correctness == "incorrect"]
    action = opt.name or opt.movement
    if not opt.joints:
        raise ValueError("joints: the selection is empty")
    unknown = [j for j in opt.joints if j not in angle_names]
    if unknown:
        what = "segment" if opt.sensor == "vicon" else "Kinect joint"
        raise ValueError(f"joints: unknown UI-PRMD {what} names {unknown}")
    if len(opt.segment_names) != 5:
        raise ValueError("segment_names: the segment rule labels exactly 5 segments")
    if not 0 < opt.min_share <= 1:
        raise ValueError(f"min_share: must be in (0, 1], got {opt.min_share}")
    opt.phase_rule.check()
    sig = opt.signal
    sig.check()
    sig.check_names(marker_names, angle_names)
    sides = [sig, sig.mirrored()] if sig.side == "either" else [sig]
    cols = [angle_names.index(j) for j in opt.joints]
    width = 3 * len(angle_names)
    files = []
    for inc in kinds:
        sensor = uiprmd_folder(folder, opt.sensor, incorrect=inc)
        angle_dir = _child(sensor, "angles")
        pos_dir = _child(sensor, "positions") or sensor / "positions"
        found = sorted(p for p in angle_dir.iterdir()
                       if (m := _NAME.match(p.name)) and m.group(1) == opt.movement
                       and bool(m.group(4)) == inc)
        if not found:
            raise ValueError(f"{angle_dir}: no {'incorrect ' if inc else ''}files of "
                             f"movement {opt.movement}")
        files += [(p, pos_dir, inc) for p in found]
    read = []
    for count, (path, pos_dir, inc) in enumerate(files, start=1):
        mv, subject, rep, _, _ = _NAME.match(path.name).groups()
        raw = _read_table(path, width).reshape(-1, len(angle_names), 3)
        pos_path = _position_file(pos_dir, path)
        pos = _read_table(pos_path, width).reshape(-1, len(marker_names), 3) * to_mm
        if len(pos) != len(raw):
            raise ValueError(f"{pos_path}: {len(pos)} frames, angles have {len(raw)}")
        q, held, raw, pos = _uiprmd_rotations(raw, pos, cols, opt, path, report)
        if opt.root_height:
            q, held = _with_root_height(q, held, raw, pos, opt, angle_names, marker_names)
        signals = [s.extract(raw, pos, angle_names, marker_names) for s in sides]
        rid = f"{mv}_{subject}_{rep}{'_inc' if inc else ''}"
        read.append((rid, subject, path, pos_path, q, signals, held, not inc))
        if progress is not None:
            progress(count, len(files))
    recs, excluded, direction = segment_read(read, sig, sides, opt.frame_rate, opt.phase_rule,
                                             opt.min_share, action, report)
    label = f"{sig.describe()}{' or its mirror' if len(sides) == 2 else ''}, {direction}s"
    mirror = stated_reflection("ui-prmd" if opt.sensor == "vicon" else "ui-prmd-kinect",
                               opt.joints)
    names, channels = tuple(opt.joints), ()
    if opt.root_height:
        names += (ROOT_HEIGHT,)
        channels = rotation_channels(opt.joints) + (Channel(ROOT_HEIGHT, "vector", 1000.0,
                                                            "mm"),)
        mirror = Reflection.of(names, dict(zip(mirror.joint_names, mirror.axes, strict=True))
                               | {ROOT_HEIGHT: "none"}, mirror.source, mirror.unpaired,
                               mirror.vertical)
    return Dataset(UIPRMD_ACTIONS.get(opt.movement, opt.movement), names,
                   tuple(opt.segment_names), tuple(recs), signal=label, excluded=excluded,
                   channels=channels, reflection=mirror)


ROOT_HEIGHT = "root height"


def _with_root_height(q, held, raw, pos, opt, angle_names, marker_names):
    """The rotations with the pelvis height appended as a vector channel (0, 0, mm)."""
    preset = SegmentSignal.preset("pelvis" if opt.sensor == "vicon" else "spine base")
    h = preset.extract(raw, pos, angle_names, marker_names)
    v = lift(np.column_stack([np.zeros_like(h), np.zeros_like(h), h]), 1000.0)
    v[~np.isfinite(h)] = np.nan
    v, lost = fill_missing(v[:, None], opt.max_gap)
    return np.concatenate([q, v], axis=1), np.concatenate([held, lost], axis=1)



def angle_frames(raw, cols, path) -> slice:
    """The frames of an angle table (T, S, 3) from the first to the last with any of the
    selected segments `cols` not zero-filled (the reader keeps these)."""
    valid = np.flatnonzero(~(raw[:, cols] == 0).all(axis=(1, 2)))
    if not valid.size:
        raise ValueError(f"{path}: every frame is zero")
    return slice(int(valid[0]), int(valid[-1]) + 1)


def _uiprmd_rotations(raw, pos, cols, opt: UIPRMDOptions, path, report=None):
    """Quaternions of the selected segments, the mask of held (unmeasured) frames, and the
    raw angles and positions trimmed to the frames with any angle. A triple with a NaN or
    infinite angle is missing, as a zero-filled one is, and `report` hears of it."""
    lost = ~np.isfinite(raw).all(axis=2)
    if lost.any():
        frames = np.flatnonzero(lost.any(axis=1))
        if report is not None:
            report(f"{path}: {int(lost.sum())} angle triples with NaN or inf in "
                   f"{frames.size} frames (first frame {frames[0]}), treated as missing")
        raw = np.where(lost[..., None], 0.0, raw)
    keep = angle_frames(raw, cols, path)
    first = keep.start
    raw, pos = raw[keep], pos[keep]
    zero = (raw[:, cols] == 0).all(axis=2)  # (T, K): a zero-filled triple is missing
    for a, b in runs(zero.all(axis=1)):
        if b - a > opt.max_gap:  # a whole stretch of frames lost: not a dropout to bridge
            raise ValueError(f"{path}: frames {a + first}-{b + first - 1} are all zero "
                             f"({b - a} > max_gap {opt.max_gap})")
    q = euler_to_wxyz(raw[:, cols], opt.euler)
    q[zero] = np.nan
    q, held = fill_missing(q, opt.max_gap)
    q[:, 0] = relative_to_first(q[:, 0])
    return q, held, raw, pos




def what_moves(folder: str | Path, movement: str, sensor: str = "vicon",
               incorrect: bool = False, progress: Callable[[int, int], None] | None = None
               ) -> pd.DataFrame:
    """Which markers and angles of one UI-PRMD movement move, per side
    (`wooedtw.data.info.movement_ranges`): for choosing a segment signal
    (`SegmentSignal`) or joints for a new movement without a script."""
    angle_names, marker_names, _, _, to_mm = SENSORS.get(sensor, (None,) * 5)
    if angle_names is None:
        raise ValueError(f"sensor: must be one of {', '.join(SENSORS)}, got {sensor!r}")
    base = uiprmd_folder(folder, sensor, incorrect)
    angle_dir = _child(base, "angles")
    pos_dir = _child(base, "positions") or base / "positions"
    files = sorted(p for p in angle_dir.iterdir()
                   if (m := _NAME.match(p.name)) and m.group(1) == movement
                   and bool(m.group(4)) == incorrect)
    if not files:
        raise ValueError(f"{angle_dir}: no files of movement {movement}")
    width = 3 * len(angle_names)

    def tables(path):
        ang = _read_table(path, width).reshape(-1, len(angle_names), 3)
        pos = _read_table(_position_file(pos_dir, path), width).reshape(
            -1, len(marker_names), 3) * to_mm
        zero = np.nan  # a zero-filled triple is missing
        return {"angle": (np.where((ang == 0).all(axis=2, keepdims=True), zero, ang),
                          angle_names, "YXZ", "deg"),
                "marker": (np.where((pos == 0).all(axis=2, keepdims=True), zero, pos),
                           marker_names, "xyz", "mm")}

    return movement_ranges(files, tables, progress)


@dataclass(frozen=True)
class UIPRMDReadOptions(Settings):
    """The UI-PRMD reader's own options (a source's keys; `UIPRMDOptions` says what each
    does).

    Attributes
    ----------
    movement : str
        The movement (m01 ... m10).
    sensor : {'vicon', 'kinect'}
    correctness : {'correct', 'incorrect', 'both'}
    euler : str
        Rotation order of the angle triples.
    root_height : bool
        Also the pelvis height as a vector channel.
    """

    section = "options"
    movement: str = "m01"
    sensor: str = "vicon"
    correctness: str = "correct"
    euler: str = "YXZ"
    root_height: bool = False

    def check(self) -> None:
        if not re.fullmatch(r"m\d\d", self.movement):
            raise ValueError(f"movement: m01 ... m10, got {self.movement!r}")
        if self.sensor not in SENSORS:
            raise ValueError(f"sensor: one of {', '.join(SENSORS)}, got {self.sensor!r}")
        if self.correctness not in CORRECTNESS:
            raise ValueError(f"correctness: one of {', '.join(CORRECTNESS)}, got "
                             f"{self.correctness!r}")

    def full(self, opts: ReadOptions, spec: DatasetSpec | None = None) -> UIPRMDOptions:
        """The `UIPRMDOptions` of these and the common options."""
        kw = dict(movement=self.movement, sensor=self.sensor, correctness=self.correctness,
                  euler=self.euler, root_height=self.root_height, max_gap=opts.max_gap)
        if opts.joints:
            kw["joints"] = tuple(opts.joints)
        if opts.frame_rate:
            kw["frame_rate"] = opts.frame_rate
        if spec is not None:
            kw.update(name=spec.action, segment_names=tuple(spec.segment_names),
                      signal=spec.signal, min_share=spec.min_share)
            if spec.phase_rule is not None:
                kw["phase_rule"] = spec.phase_rule
        return UIPRMDOptions(**kw).for_sensor()


class UIPRMDReader(Reader):
    """UI-PRMD: the files of one movement (option ``movement``), each one repetition."""

    name = "ui-prmd"
    summary = ("UI-PRMD's Vicon or Kinect angle and position files (one movement, each "
               "file one repetition)")
    suffixes = ("_angles.txt", "_angles.txt.gz")
    options = UIPRMDReadOptions

    def files(self, source, own=None) -> list[SourceFile]:
        own = own or UIPRMDReadOptions()
        out = []
        kinds = [False, True] if own.correctness == "both" else [
            own.correctness == "incorrect"]
        for inc in kinds:
            angle_dir = _child(uiprmd_folder(source, own.sensor, incorrect=inc), "angles")
            found = sorted(p for p in angle_dir.iterdir()
                           if (m := _NAME.match(p.name)) and m.group(1) == own.movement
                           and bool(m.group(4)) == inc)
            if not found:
                raise ValueError(f"{angle_dir}: no {'incorrect ' if inc else ''}files of "
                                 f"movement {own.movement}")
            out += [SourceFile(p, p.name, _NAME.match(p.name).group(2)) for p in found]
        return out

    def takes(self, source, opts: ReadOptions | None = None, own=None, progress=None):
        opts, own = opts or ReadOptions(), own or UIPRMDReadOptions()
        self.check_options(opts)
        opt = own.full(opts)
        angle_names, marker_names, _, _, to_mm = SENSORS[opt.sensor]
        unknown = [j for j in opt.joints if j not in angle_names]
        if unknown:
            raise ValueError(f"joints: unknown UI-PRMD names {unknown}")
        cols = [angle_names.index(j) for j in opt.joints]
        width = 3 * len(angle_names)
        files = self.files(source, own)
        out = []
        for count, f in enumerate(files, start=1):
            raw = _read_table(f.path, width).reshape(-1, len(angle_names), 3)
            pos_dir = _child(f.path.parent.parent, "positions") or (
                f.path.parent.parent / "positions")
            pos_path = _position_file(pos_dir, f.path)
            pos = _read_table(pos_path, width).reshape(-1, len(marker_names), 3) * to_mm
            if len(pos) != len(raw):
                raise ValueError(f"{pos_path}: {len(pos)} frames, angles have {len(raw)}")
            q, held, raw, pos = _uiprmd_rotations(raw, pos, cols, opt, f.path)
            q = np.where(held[..., None], np.nan, q)
            subject = subject_of(f, opts)
            mv, _, rep, inc, _ = _NAME.match(f.path.name).groups()
            rid = f"{mv}_{subject}_{rep}{'_inc' if inc else ''}"
            out.append(Take(rid, subject, q, opt.frame_rate, tuple(opt.joints), (),
                            str(f.path), stated_reflection(
                                "ui-prmd" if opt.sensor == "vicon" else "ui-prmd-kinect",
                                opt.joints), True, pos, marker_names, raw, angle_names,
                            "YXZ"))
            if progress is not None:
                progress(count, len(files))
        return out

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress=None, report=None) -> Dataset:
        opts, own = opts or ReadOptions(), own or UIPRMDReadOptions()
        return read_uiprmd(source, own.full(opts, spec), progress=progress, report=report)
