"""Acclaim ASF/AMC in: the skeleton and motion files of the CMU motion-capture database.

An ASF file states a skeleton: units, the root (its channel order, rotation order,
position, orientation) and per bone its direction and length in the rest pose, its local
axes (``axis ax ay az XYZ``), its degrees of freedom and the hierarchy. An AMC file holds
per frame each bone's degrees of freedom in that order (degrees unless ``:RADIANS``).

A bone's rotation relative to its parent is ``L = C M C^-1`` with C its axis rotation
and M the rotation of its dofs (applied in the order listed), both in world-aligned
frames: in the rest pose every bone frame is the world frame, so one reflection serves
every joint. The CMU convention is x to the subject's left and y up, so every joint
mirrors in its x axis (`mirroring.ACCLAIM_AXES`) and pairs by the ``l``/``r`` prefix
(``lfemur``/``rfemur``; ``lowerback`` stays midline). Forward kinematics gives each
bone's end in mm (the CMU length unit, inches times ``:units length``), so segment signals
can read bone positions by bone name (the root's position is ``root``).

No maintained Python package reads this format (the one on PyPI is a 2021 0.0.2), so it is
read here.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ...settings import Settings
from ..files import files_below, read_lines
from ..mirroring import stated_reflection
from ..recording import Dataset
from ..rotations import from_wxyz, relative_to_first, to_wxyz, without_heading
from ..segmenting import PhaseRule, SegmentSignal, checked_rule, segment_read
from ..takes import Take, take_id
from .base import DatasetSpec, Reader, ReadOptions, SourceFile, frame_rate_of, subject_of

_MM_PER_INCH = 25.4


@dataclass(frozen=True)
class Bone:
    name: str
    parent: str
    direction: np.ndarray  # unit vector, world frame at rest
    length: float  # mm
    axis: Rotation  # C
    dof: tuple[str, ...]  # e.g. ('rx', 'ry', 'rz')


@dataclass(frozen=True)
class Skeleton:
    """An ASF skeleton: bones in an order where every parent comes first."""

    path: Path
    bones: tuple[Bone, ...]
    root_order: tuple[str, ...]  # e.g. ('tx', 'ty', 'tz', 'rx', 'ry', 'rz')
    root_axis: Rotation
    root_position: np.ndarray  # mm
    mm_per_unit: float
    degrees: bool

    @property
    def names(self) -> tuple[str, ...]:
        return ("root",) + tuple(b.name for b in self.bones)


def _fail(path, line, why):
    raise ValueError(f"{path}: line {line}: {why}")


def _floats(path, line, parts, n, exact: bool = False, bone: str = ""):
    """`n` finite numbers from `parts` (with `exact`, no more either: an AMC bone line);
    ValueError naming the file, the line and what is wrong."""
    what = f"{bone} " if bone else ""
    if exact and len(parts) != n:
        _fail(path, line, f"{what}has {len(parts)} value{'s' * (len(parts) != 1)}, its "
                          f"degrees of freedom are {n}")
    try:
        values = [float(p) for p in parts[:n]]
    except ValueError:
        _fail(path, line, f"{what}expected {n} number{'s' * (n > 1)}, got "
                          f"{' '.join(parts[:n])!r}")
    if len(values) != n:
        _fail(path, line, f"{what}expected {n} number{'s' * (n > 1)}, got {len(values)}")
    if not all(np.isfinite(values)) or any(abs(v) > 1e9 for v in values):
        _fail(path, line, f"{what}{' '.join(parts[:n])!r} is not {n} finite number"
                          f"{'s' * (n > 1)} of a pose")
    return np.array(values)


#: the degrees of freedom an ASF bone may have, and an axis order's letters
_DOFS = {"rx", "ry", "rz", "tx", "ty", "tz", "l"}


def _order(path, line, text: str) -> str:
    if len(text) != 3 or set(text.upper()) != {"X", "Y", "Z"}:
        _fail(path, line, f"axis order {text!r} is not a permutation of XYZ")
    return text


def _value(path, line, parts, key: str) -> str:
    if len(parts) < 2:
        _fail(path, line, f"{key!r} has no value")
    return parts[1]


def _euler(order: str, angles, degrees: bool) -> Rotation:
    """The Acclaim's rotation of `angles` about `order`'s axes applied in that order (so
    'XYZ' is Rz Ry Rx): scipy's extrinsic lower-case sequence."""
    return Rotation.from_euler(order.lower(), angles, degrees=degrees)


def read_asf(path: str | Path) -> Skeleton:
    """Read an ASF skeleton; ValueError naming the file and line for a malformed one."""
    path = Path(path)
    lines = read_lines(path)
    section, length_unit, degrees = "", 1.0, True
    root = {"order": ("tx", "ty", "tz", "rx", "ry", "rz"), "axis": "XYZ",
            "position": np.zeros(3), "orientation": np.zeros(3)}
    bones, current, parents = {}, None, {}
    for no, raw in enumerate(lines, start=1):
        text = raw.split("#", 1)[0].strip()
        if not text:
            continue
        if text.startswith(":"):
            section, *rest = text.split()
            continue
        parts = text.split()
        key = parts[0].lower()
        if section == ":units":
            if key == "length":
                length_unit = float(_floats(path, no, parts[1:], 1)[0])
                if not length_unit > 0:
                    _fail(path, no, f"length unit {length_unit:g} is not positive")
            elif key == "angle":
                unit = _value(path, no, parts, key).lower()
                if not unit.startswith(("deg", "rad")):
                    _fail(path, no, f"angle unit {parts[1]!r} is neither deg nor rad")
                degrees = unit.startswith("deg")
        elif section == ":root":
            if key == "order":
                root["order"] = tuple(p.lower() for p in parts[1:])
                bad = [p for p in root["order"] if p not in _DOFS - {"l"}]
                if bad or len(set(root["order"])) != len(root["order"]):
                    _fail(path, no, f"root order {' '.join(parts[1:])!r} is not channels "
                                    "among tx ty tz rx ry rz, each once")
            elif key == "axis":
                root["axis"] = _order(path, no, _value(path, no, parts, key))
            elif key in ("position", "orientation"):
                root[key] = _floats(path, no, parts[1:], 3)
        elif section == ":bonedata":
            if key == "begin":
                current = {"dof": ()}
            elif key == "end":
                if current is None or "name" not in current:
                    _fail(path, no, "a bone without a name")
                for need in ("direction", "length", "axis"):
                    if need not in current:
                        _fail(path, no, f"bone {current['name']!r} has no {need}")
                bones[current["name"]] = current
                current = None
            elif current is None:
                _fail(path, no, f"{key!r} outside a bone's begin ... end")
            elif key == "name":
                current["name"] = _value(path, no, parts, key)
            elif key == "direction":
                d = _floats(path, no, parts[1:], 3)
                current["direction"] = d / (np.linalg.norm(d) or 1.0)
            elif key == "length":
                current["length"] = float(_floats(path, no, parts[1:], 1)[0])
                if current["length"] < 0:
                    _fail(path, no, f"bone length {current['length']:g} is negative")
            elif key == "axis":
                current["axis"] = (_floats(path, no, parts[1:], 3),
                                   _order(path, no, parts[4]) if len(parts) > 4 else "XYZ")
            elif key == "dof":
                current["dof"] = tuple(p.lower() for p in parts[1:])
                bad = [p for p in current["dof"] if p not in _DOFS]
                if bad or len(set(current["dof"])) != len(current["dof"]):
                    _fail(path, no, f"degrees of freedom {' '.join(parts[1:])!r}: each "
                                    "once, among rx ry rz tx ty tz l")
        elif section == ":hierarchy" and key not in ("begin", "end"):
            for child in parts[1:]:
                parents[child] = parts[0]
    if not bones:
        raise ValueError(f"{path}: no bones (not an ASF skeleton?)")
    order, seen = [], {"root"}
    while len(order) < len(bones):  # file order, each bone after its parent
        before = len(order)
        for n in bones:
            if n not in seen and parents.get(n) in seen:
                order.append(n)
                seen.add(n)
        if len(order) == before:
            lost = sorted(n for n in bones if n not in seen)
            raise ValueError(f"{path}: bones {lost[:5]} are not reached from the root in "
                             f":hierarchy")
    scale = _MM_PER_INCH / length_unit
    made = []
    for n in order:
        b = bones[n]
        angles, axis_order = b["axis"]
        made.append(Bone(n, parents[n], b["direction"], b["length"] * scale,
                         _euler(axis_order, angles, degrees), b["dof"]))
    return Skeleton(path, tuple(made), root["order"],
                    _euler(root["axis"], root["orientation"], degrees),
                    root["position"] * scale, scale, degrees)


def read_amc(path: str | Path, skeleton: Skeleton) -> dict[str, np.ndarray]:
    """Per bone (and 'root') its dof values per frame (T, n_dof); ValueError naming the
    file and line for a bad frame."""
    path = Path(path)
    lines = read_lines(path)
    width = {"root": len(skeleton.root_order)} | {b.name: len(b.dof) for b in skeleton.bones}
    frames, cur = [], None
    for no, raw in enumerate(lines, start=1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        if text.startswith(":"):
            if text.upper().startswith(":RADIANS") and skeleton.degrees:
                raise ValueError(f"{path}: line {no}: radians, the skeleton's angles are "
                                 f"degrees")
            continue
        parts = text.split()
        if len(parts) == 1 and re.fullmatch(r"\d+", parts[0]):
            cur = {}
            frames.append(cur)
            continue
        if cur is None:
            _fail(path, no, "values before the first frame number")
        name = parts[0]
        if name not in width:
            _fail(path, no, f"bone {name!r} is not in {skeleton.path.name}")
        if name in cur:
            _fail(path, no, f"bone {name!r} twice in one frame")
        cur[name] = _floats(path, no, parts[1:], width[name], exact=True, bone=name)
    if not frames:
        raise ValueError(f"{path}: no frames")
    out = {}
    for name, n in width.items():
        rows = [f.get(name, np.zeros(n)) for f in frames]  # a bone left out: its rest pose
        out[name] = np.array(rows).reshape(len(frames), n)
    return out


def motion(skeleton: Skeleton, values: dict[str, np.ndarray]
           ) -> tuple[np.ndarray, np.ndarray]:
    """Rotations (T, B + 1, 4) (the root's in the world, every bone's relative to its
    parent in world-aligned frames) and forward kinematics: positions (T, B + 1, 3) in mm
    of the root and of each bone's end."""
    root = values["root"]
    t = len(root)
    deg = skeleton.degrees
    trans = np.zeros((t, 3))
    rot_axes, rot_vals = [], []
    for k, ch in enumerate(skeleton.root_order):
        if ch.startswith("t"):
            trans[:, "xyz".index(ch[1])] = root[:, k] * skeleton.mm_per_unit
        else:
            rot_axes.append(ch[1])
            rot_vals.append(root[:, k])
    c = skeleton.root_axis
    m = (Rotation.from_euler("".join(rot_axes), np.column_stack(rot_vals), degrees=deg)
         if rot_axes else Rotation.identity(t))
    local = [c * m * c.inv()]
    for b in skeleton.bones:
        turns = [k for k, d in enumerate(b.dof) if d.startswith("r")]  # not tx, l
        r = (Rotation.from_euler("".join(b.dof[k][1] for k in turns),
                                 values[b.name][:, turns], degrees=deg)
             if turns else Rotation.identity(t))
        local.append(b.axis * r * b.axis.inv())
    q = np.stack([to_wxyz(r) for r in local], axis=1)
    return q, forward(skeleton, q, skeleton.root_position + trans)


def forward(skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray) -> np.ndarray:
    """Positions (T, B + 1, 3) in mm of the root (`root`, (T, 3)) and each bone's end, from
    rotations (T, B + 1, 4) as `motion` gives them."""
    names = skeleton.names
    world = {"root": from_wxyz(rotations[:, 0])}
    pos = {"root": np.asarray(root, dtype=float)}
    for k, b in enumerate(skeleton.bones, start=1):
        world[b.name] = world[b.parent] * from_wxyz(rotations[:, k])
        pos[b.name] = pos[b.parent] + world[b.name].apply(b.direction * b.length)
    return np.stack([pos[n] for n in names], axis=1)


def _skeleton_for(amc: Path, folder: Path) -> Path:
    """The ASF of an AMC: in its folder or a folder above it (up to `folder`), the one
    named as the AMC's stem up to its last '_' (CMU: 86_01.amc -> 86.asf), or whose
    name the AMC's stem starts with, or the only ASF there."""
    stem = amc.stem.rsplit("_", 1)[0]
    here, place = [], amc.parent
    while True:
        here = sorted(p for p in place.iterdir() if p.suffix.lower() == ".asf")
        for p in here:
            if p.stem == stem:
                return p
        starts = [p for p in here if amc.stem.startswith(p.stem)]
        if len(starts) == 1:
            return starts[0]
        if len(here) == 1:
            return here[0]
        if here or place == folder or folder not in place.parents:
            break
        place = place.parent
    raise ValueError(f"{amc}: no skeleton {stem}.asf beside it ({len(here)} .asf files in "
                     f"{place}; name the skeleton with the asf-amc option skeleton)")


def _asf_subject(asf: Path, amc: Path) -> str:
    """The subject an ASF names for an AMC: the skeleton's name where the AMC's starts
    with it (CMU: 86.asf, 86_01.amc); else "" (one ASF for several people's files must
    not make them one subject: the AMC's own name says who)."""
    return asf.stem if amc.stem.startswith(asf.stem) else ""


def read_acclaim_folder(folder: str | Path, action: str, segment_names: Sequence[str],
                        signal: SegmentSignal, *, joints: Sequence[str] = (),
                        frame_rate: float = 120.0,
                        phase_rule: PhaseRule | None = None, min_share: float = 1.0,
                        progress: Callable[[int, int], None] | None = None,
                        report: Callable[[str], None] | None = None) -> Dataset:
    """A data set of one movement from the AMC files below `folder` (one repetition each),
    each with its subject's ASF (`_skeleton_for`; the subject is the ASF's name).

    Joints are the root and the bones (or `joints`, by bone name; the root, if kept,
    relative to its first frame); `signal` reads bone end positions by name (``markers``:
    ``["root"]`` with axis y is the pelvis height, ``["rtibia"]`` the right ankle); AMC
    files carry no frame rate (CMU: 120).
    """
    folder = Path(folder)
    files = files_below(folder, ".amc")
    if signal.kind == "angle":
        raise ValueError("signal: an ASF/AMC folder gives bone positions (markers: bone "
                         "names), not angle tables")
    rule = checked_rule(phase_rule, signal, segment_names)
    skeletons: dict[Path, Skeleton] = {}
    read, names, sides = [], None, None
    for count, path in enumerate(files, start=1):
        asf = _skeleton_for(path, folder)
        sk = skeletons.get(asf) or skeletons.setdefault(asf, read_asf(asf))
        q, pos = motion(sk, read_amc(path, sk))
        if names is None:
            names = tuple(joints) or sk.names
            sides = [signal, signal.mirrored(sk.names)] if signal.side == "either" \
                else [signal]
        unknown = [n for n in names if n not in sk.names]
        if unknown:
            raise ValueError(f"{asf}: no bone {unknown[0]!r} (joints)")
        signal.check_names(sk.names, ())
        q = q[:, [sk.names.index(n) for n in names]]
        if names[0] == "root":
            q[:, 0] = relative_to_first(q[:, 0])
        values = [s.extract(np.zeros((len(q), 0, 3)), pos, (), sk.names) for s in sides]
        rid = path.relative_to(folder).with_suffix("").as_posix().replace("/", "_")
        held = np.zeros(q.shape[:2], dtype=bool)
        read.append((rid, _asf_subject(asf, path) or subject_of(
            SourceFile(path, path.name), ReadOptions()), path, path, q, values, held, None))
        if progress is not None:
            progress(count, len(files))
    recs, excluded, direction = segment_read(read, signal, sides, frame_rate, rule,
                                             min_share, action, report)
    label = f"{signal.describe()}{' or its mirror' if len(sides) == 2 else ''}, {direction}s"
    return Dataset(action, tuple(names), tuple(segment_names), tuple(recs), signal=label,
                   excluded=excluded, reflection=stated_reflection("acclaim", names))


@dataclass(frozen=True)
class AcclaimOptions(Settings):
    """The ASF/AMC reader's own options (a source's ``options``).

    Attributes
    ----------
    skeleton : str
        The ASF of every AMC file ("": each AMC's own, found beside it).
    heading : {'free', 'room'}
        The root's rotation in a whole take: its turn about the vertical (y) taken out
        ('free': how the body is tilted, the same whichever way the person faces the
        room), or as the file has it ('room').
    """

    section = "options"
    skeleton: str = ""
    heading: str = "free"

    def check(self) -> None:
        if self.heading not in ("free", "room"):
            raise ValueError(f"heading: free or room, got {self.heading!r}")


class AcclaimReader(Reader):
    """ASF/AMC: each AMC file a take of its ASF skeleton (the CMU database)."""

    name = "asf-amc"
    summary = ("Acclaim ASF/AMC motion capture (the CMU database): AMC files with their "
               "subjects' ASF skeletons")
    suffixes = (".amc",)
    options = AcclaimOptions
    usual_rate = 120.0
    default_signal = "root height"

    selects_joints = True

    def take(self, f: SourceFile, opts: ReadOptions, own=None) -> Take:
        own = own or AcclaimOptions()
        asf = Path(own.skeleton) if own.skeleton else _skeleton_for(f.path, f.path.parents[
            len(Path(f.relative).parts) - 1])
        sk = _skeletons(asf)
        q, pos = motion(sk, read_amc(f.path, sk))
        names = tuple(opts.joints) or sk.names
        unknown = [n for n in names if n not in sk.names]
        if unknown:
            raise ValueError(f"{asf}: no bone {unknown[0]!r} (joints)")
        q = q[:, [sk.names.index(n) for n in names]]
        if names[0] == "root" and own.heading == "free":
            q[:, 0] = without_heading(q[:, 0], "y")
        subject = subject_of(f, opts, _asf_subject(asf, f.path))
        return Take(take_id(subject, f.relative), subject, q,
                    frame_rate_of(f, opts, None, self.usual_rate), names, (), str(f.path),
                    stated_reflection("acclaim", names), True, pos, sk.names)

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress=None, report=None) -> Dataset:
        opts = opts or ReadOptions()
        return read_acclaim_folder(source, spec.action, spec.segment_names, spec.signal,
                                   joints=opts.joints, frame_rate=opts.frame_rate
                                   or self.usual_rate, phase_rule=spec.phase_rule,
                                   min_share=spec.min_share, progress=progress, report=report)


_SKELETONS: dict = {}


def _skeletons(path: Path) -> Skeleton:
    """`read_asf`, once per file and modification time."""
    key = (str(path.resolve()), path.stat().st_mtime_ns if path.exists() else 0)
    if key not in _SKELETONS:
        _SKELETONS[key] = read_asf(path)
    return _SKELETONS[key]
