"""The Physical Therapy Exercises Dataset (Yurtman and Barshan; wearable IMUs): its
sessions as channels, its executions as recordings, its test sessions with truth.

Layout (``../shared/data/physio-imu/README.md``): ``s<S>/e<E>/u<U>/template_session.txt``
and ``test.txt`` (25 Hz, acc / gyr / mag per unit, the five units' rows in step),
``s<S>/e<E>/template_times.txt`` (the template of each execution type: time indices of the
template session, 1-based, some with halves) and ``annotations/annotations_s<S>_e<E>
_annotations.csv`` (every execution of the test session: 0-based start, end exclusive,
type 0 correct, 1 too fast, 2 low amplitude).

Segments: the signal is the turn of the unit that turns most in the exercise (its
orientation by a Madgwick filter, accelerometer and gyroscope, angle from the execution's
first frame), cut by the event rule; an execution whose signal does not fit is aligned to
its template (`wooedtw.data.cutting`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..annotations import AnnotationFormat, Annotations, read_annotations, read_table
from ..cutting import executions, session_of, turn_angle
from ..files import folder_in_place, read_text
from ..imu import AXES, TRIADS, ImuRecording, ImuRepresentation, OrientationFilter
from ..other_executions import other_executions
from ..recording import Dataset, Recording, save
from ..segmenting import PhaseRule
from ..sessions import Session, load_session, save_session
from ..takes import Take, take_id
from .base import Reader, ReadOptions, SourceFile, subject_of
from .imu_table import ImuReadOptions, imu_take

#: the physio-imu files' header, in order
PHYSIO_COLUMNS = ["time index", *(f"{t}_{a}" for t in TRIADS for a in AXES)]


def read_physio_unit(path) -> np.ndarray:
    """One unit's file of the physio-imu layout (``time index;acc_x;...;mag_z``, time
    index 1, 2, ...): (T, 9)."""
    path = Path(path)
    lines = read_text(path).splitlines()
    if not lines or [c.strip() for c in lines[0].split(";")] != PHYSIO_COLUMNS:
        raise ValueError(f"{path}: header is not '{';'.join(PHYSIO_COLUMNS)}'")
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split(";")
        if len(parts) != 10:
            raise ValueError(f"{path}: line {n} has {len(parts)} values, expected 10")
        try:
            values = [float(p) for p in parts]
        except ValueError:
            raise ValueError(f"{path}: line {n} is not numbers") from None
        if values[0] != len(rows) + 1:
            raise ValueError(f"{path}: line {n} has time index {parts[0]}, expected "
                             f"{len(rows) + 1}")
        rows.append(values[1:])
    if not rows:
        raise ValueError(f"{path}: no samples")
    return np.array(rows)


PHYSIO_RATE = 25.0
PHYSIO_UNITS = ("u1", "u2", "u3", "u4", "u5")


def read_physio_imu(root, subject: int, exercise: int, part: str = "test") -> ImuRecording:
    """A session of the Physical Therapy Exercises Dataset: ``s<subject>/e<exercise>/u1..u5/
    <part>.txt(.gz)``, `part` ``test`` or ``template_session``; the units must have the same
    number of rows."""
    if part not in ("test", "template_session"):
        raise ValueError(f"part: 'test' or 'template_session', got {part!r}")
    folder = Path(root) / f"s{subject}" / f"e{exercise}"
    units = []
    for u in PHYSIO_UNITS:
        base = folder / u / f"{part}.txt"
        path = base if base.exists() else base.with_suffix(".txt.gz")
        units.append(read_physio_unit(path))
    lengths = {len(x) for x in units}
    if len(lengths) != 1:
        raise ValueError(f"{folder}: the units have different numbers of samples "
                         f"{[len(x) for x in units]}")
    return ImuRecording(np.stack(units, axis=1), PHYSIO_UNITS, PHYSIO_RATE,
                        f"s{subject}/e{exercise}/{part}")


SUBJECTS = (1, 2, 3, 4, 5)
EXERCISES = (1, 2, 3, 4, 5, 6, 7, 8)
TYPES = ("correct", "too fast", "low amplitude")
SEGMENTS = ("rest", "moving out", "held", "moving back", "rest again")


def action_name(exercise: int) -> str:
    return f"e{exercise}"


def template_times(root, subject: int, exercise: int, n_frames: int) -> list[tuple[str, int,
                                                                                     int]]:
    """The template of each execution type: (type, first, last) frames, 0-based, last
    inclusive, from ``template_times.txt`` (1-based time indices, halves rounded inwards)."""
    path = Path(root) / f"s{subject}" / f"e{exercise}" / "template_times.txt"
    try:
        table = pd.read_csv(path, sep=";")
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path}: not a template-times table ({exc})") from None
    cols = ["execution type", "start", "end"]
    if list(table.columns) != cols:
        raise ValueError(f"{path}: header is not '{';'.join(cols)}'")
    out = []
    for row in table.itertuples(index=False):
        k, a, b = int(row[0]), math.ceil(float(row[1])) - 1, math.floor(float(row[2])) - 1
        if not (1 <= k <= len(TYPES)) or not 0 <= a < b < n_frames:
            raise ValueError(f"{path}: row {list(row)} is not a type 1-3 with 1 <= start < "
                             f"end <= {n_frames}")
        out.append((TYPES[k - 1], a, b))
    return out


def is_annotated(template: Recording) -> bool:
    """Whether a template of `read_exercise` is the template session's annotated one of
    its type (not one found from it)."""
    return "_found_" not in template.id


def signal_of(orientation: np.ndarray) -> Callable[[int, int], np.ndarray]:
    """The segment signal of an execution first..last: its turn from its first frame."""
    return lambda first, last: turn_angle(orientation[first:last + 1], 0)


def orientation_of(raw: ImuRecording, unit: int) -> np.ndarray:
    """One unit's orientation (T, 1, 4) by a Madgwick filter of its accelerometer and
    gyroscope (no magnetometer: the turn angle needs no heading)."""
    f = OrientationFilter(raw.frame_rate, "madgwick", use_mag=False)
    return f.run(raw.samples[:, unit])[:, None]


@dataclass(frozen=True)
class PhysioSession:
    """One subject's test session of one action (its executions are `repetitions`)."""

    subject: str
    action: str
    session: Session
    repetitions: tuple[Recording, ...] = ()


def read_exercise(root, exercise: int, rep: ImuRepresentation,
                  subjects: Sequence[int] = SUBJECTS, rule: PhaseRule | None = None,
                  min_range: float = 5.0,
                  progress: Callable[[str], None] | None = None, found: int = 0
                  ) -> tuple[Dataset, Dataset, list[PhysioSession]]:
    """One exercise of every subject: the test sessions' executions (a data set, for the
    per-action study), the template sessions' chosen templates (one per execution type and
    subject) and the test sessions with truth.

    The segment signal is the turn (degrees from the execution's first frame) of the unit
    that turns most in the exercise's executions (median over all of them), from a
    Madgwick filter run over the whole session; where it does not fit, a test execution
    is aligned to the subject's template of its type (or any of its templates whose
    signal fitted).

    With `found` > 0, the templates also hold up to that many more executions of each
    type from the template session (which has three of each, one annotated), found from
    the annotated one (`wooedtw.data.other_executions`; ids ``<subject>_<action>_found_<k>``,
    `is_annotated` tells them apart): no test data is read to find them."""
    if exercise not in EXERCISES:
        raise ValueError(f"exercise: {exercise!r} is not one of the data set's "
                         f"{EXERCISES[0]}-{EXERCISES[-1]}")
    if not isinstance(found, (int, np.integer)) or not 0 <= found <= 10:
        raise ValueError(f"found: a count of executions per type in 0-10, got {found!r}")
    if not subjects or set(subjects) - set(SUBJECTS):
        raise ValueError(f"subjects: {list(subjects)} are not among {list(SUBJECTS)}")
    action = action_name(exercise)
    rule = rule or PhaseRule(baseline_s=0.12)
    raw = {}
    for s in subjects:
        raw[s] = (read_physio_imu(root, s, exercise, "template_session"),
                  read_physio_imu(root, s, exercise, "test"))
    notes = {s: read_annotations(Path(root) / "annotations" /
                                 f"annotations_s{s}_e{exercise}_annotations.csv",
                                 raw[s][1].n_frames, action, TYPES) for s in subjects}
    units = raw[subjects[0]][1].units
    turns = {(s, k): [orientation_of(r, u) for u in range(len(units))]
             for s in subjects for k, r in enumerate(raw[s])}
    excursion = [np.median([turn_angle(turns[s, 1][u][a:b + 1], 0).max()
                            for s in subjects
                            for a, b in zip(notes[s].first, notes[s].last, strict=True)])
                 for u in range(len(units))]
    unit = int(np.argmax(excursion))
    channels = rep.channel_list(units)
    tests, templates, sessions = [], [], []
    for s in subjects:
        subj = f"s{s}"
        tmpl_raw, test_raw = raw[s]

        times = template_times(root, s, exercise, tmpl_raw.n_frames)
        picked = Annotations(np.array([a for _, a, _ in times]),
                             np.array([b for _, _, b in times]), (action,) * len(times),
                             tuple(k for k, _, _ in times))
        tmpl_frames = rep.frames(tmpl_raw)
        mine = executions(tmpl_frames, picked, tmpl_raw.frame_rate, subj,
                          f"{subj}_{action}_template", signal_of(turns[s, 0][unit]), rule,
                          min_range, source=tmpl_raw.source, strict=False)
        templates += mine
        by_type = {r.execution: r for r in mine if r.source.endswith("segments: signal")}
        if found:
            more = other_executions(tmpl_frames, picked, found)

            def anchor(label, kind, mine=mine):
                return next(r for r in mine if r.execution == kind)

            templates += executions(tmpl_frames, more, tmpl_raw.frame_rate, subj,
                                    f"{subj}_{action}_found", signal_of(turns[s, 0][unit]),
                                    rule, min_range, anchor,
                                    f"{tmpl_raw.source} (found by its annotated execution)")

        def reference(label, kind, by_type=by_type):
            return by_type.get(kind) or next(iter(by_type.values()), None)

        frames = rep.frames(test_raw)
        reps = executions(frames, notes[s], test_raw.frame_rate, subj, f"{subj}_{action}",
                          signal_of(turns[s, 1][unit]), rule, min_range, reference,
                          test_raw.source)
        tests += reps
        sessions.append(PhysioSession(subj, action, session_of(
            frames, notes[s], reps, test_raw.frame_rate, subj, [action]), tuple(reps)))
        if progress is not None:
            how = [r.source.rsplit(" ", 1)[-1] for r in reps]
            progress(f"physio-imu {action}: {subj} read, {len(reps)} executions "
                     f"({how.count('signal')} segmented by the signal of {units[unit]}, "
                     f"{how.count('alignment')} by alignment to a template)")
    names = tuple(c.name for c in channels)
    label = f"turn of {units[unit]} (deg)"
    ds = Dataset(action, names, SEGMENTS, tuple(tests), label, channels=tuple(channels),
                 rest_relative=False)
    tm = Dataset(action, names, SEGMENTS, tuple(templates), label, channels=tuple(channels),
                 rest_relative=False)
    return ds, tm, sessions


def write_exercise(ds: Dataset, templates: Dataset, sessions: Sequence[PhysioSession],
                   dataset_out, templates_out, sessions_out) -> None:
    """The three outputs of `read_exercise`: the executions, the templates (data sets)
    and the sessions, one folder per subject (`wooedtw.data.sessions.save_session`)."""
    save(ds, dataset_out)
    save(templates, templates_out)
    folder = Path(sessions_out)
    with folder_in_place(folder) as tmp:
        for ps in sessions:
            save_session(ps.session, tmp / ps.subject)


def read_sessions(folder, action: str) -> list[PhysioSession]:
    """The sessions `write_exercise` wrote (their repetitions are in the data set)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: missing (the sessions of {action})")
    out = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        s = load_session(sub)
        out.append(PhysioSession(s.subject, action, s))
    if not out:
        raise ValueError(f"{folder}: no sessions")
    return out


@dataclass(frozen=True)
class PhysioReadOptions(ImuReadOptions):
    """The physio-imu reader's own options: the representation, and which part of each
    exercise's recordings are takes.

    Attributes
    ----------
    part : {'test', 'template_session', 'both'}
    """

    section = "options"
    part: str = "test"

    def check(self) -> None:
        super().check()
        if self.part not in ("test", "template_session", "both"):
            raise ValueError(f"part: test, template_session or both, got {self.part!r}")


class PhysioReader(Reader):
    """The physio-imu layout: every subject's and exercise's test session (and template
    session) a take; the test sessions come with their annotation tables."""

    name = "physio-imu"
    summary = ("the Physical Therapy Exercises Dataset's layout (s<S>/e<E>/u1..u5/*.txt, "
               "annotations/)")
    suffixes = ("test.txt", "test.txt.gz", "template_session.txt", "template_session.txt.gz")
    options = PhysioReadOptions
    usual_rate = PHYSIO_RATE

    def files(self, source, own=None) -> list[SourceFile]:
        own = own or PhysioReadOptions()
        root = Path(source)
        if not root.is_dir():
            raise ValueError(f"{root}: not a folder (the physio-imu layout s<S>/e<E>/u1 ...)")
        parts = ("test", "template_session") if own.part == "both" else (own.part,)
        out = []
        for sub in sorted(root.glob("s*/e*"), key=lambda q: (len(str(q)), str(q))):
            m = re.fullmatch(r"s(\d+)", sub.parent.name), re.fullmatch(r"e(\d+)", sub.name)
            if not all(m) or not (sub / "u1").is_dir():
                continue
            for part in parts:
                out.append(SourceFile(sub / "u1" / f"{part}.txt",
                                      f"{sub.parent.name}/{sub.name}/{part}",
                                      sub.parent.name))
        if not out:
            raise ValueError(f"{root}: no s<S>/e<E>/u1 folders (not the physio-imu layout)")
        return out

    def takes(self, source, opts: ReadOptions | None = None, own=None, progress=None):
        opts, own = opts or ReadOptions(), own or PhysioReadOptions()
        self.check_options(opts)
        files = self.files(source, own)
        out = []
        for count, f in enumerate(files, start=1):
            sub, ex, part = f.relative.split("/")
            raw = read_physio_imu(source, int(sub[1:]), int(ex[1:]), part)
            if opts.frame_rate:
                raw = ImuRecording(raw.samples, raw.units, opts.frame_rate, raw.source)
            subject = subject_of(f, opts)
            t = imu_take(raw, own.representation(), take_id(subject, f.relative), subject)
            out.append(t.selected(opts.joints) if opts.joints else t)
            if progress is not None:
                progress(count, len(files))
        return out

    def annotation_rows(self, source, take: Take):
        """The annotation table of a test session's take: (rows, format, label, types),
        or None for a template session."""
        sub, ex, part = take.id.split("_", 2)
        if part != "test":
            return None
        path = Path(source) / "annotations" / f"annotations_{sub}_{ex}_annotations.csv"
        return path, read_table(path), AnnotationFormat(), action_name(int(ex[1:])), TYPES
