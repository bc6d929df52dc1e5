"""What every reader shares: the options every format takes the same way, where the files
of a source are, and the interface a format implements once to work everywhere.

A **source** is a file, a folder (every file of the format anywhere below it, sorted) or
a **manifest**: a CSV with a ``path`` column (relative to the manifest's folder) and
optionally ``subject`` and ``frame_rate`` per file. Each file (for physio-imu, each
session) is one take (`wooedtw.data.takes.Take`).

A **subject** is found the same way for every format: `ReadOptions.subject` for every
file if given; else the manifest's ``subject``; else, for a file in a sub-folder of the
folder read, that sub-folder's name; else what the format itself says (an ASF skeleton's
name); else the first group of `ReadOptions.subject_pattern` in the file's name (by
default what comes before its first '_', '-' or space: ``13_29.amc`` is subject 13).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ...settings import Settings
from ..recording import Dataset
from ..segmenting import PhaseRule, SegmentSignal
from ..takes import Take

#: what `Reader.read` reports progress with: (files done, files in all)
Progress = Callable[[int, int], None]

#: length units a position may come in, in mm
LENGTH_UNITS = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}


@dataclass(frozen=True)
class ReadOptions(Settings):
    """The options every reader takes the same way (``wooedtw ingest`` options, keys of a
    workflow source).

    Attributes
    ----------
    frame_rate : float
        Frames per second: the rate of formats whose files carry none (ASF/AMC, tables),
        or the rate to use instead of the file's (time stamps that jitter); 0 takes the
        file's (or the format's usual one: CMU's 120 for AMC).
    units : str
        Length unit of positions where a file does not say it: mm, cm, m or in ("": the
        format's own); C3D files without POINT:UNITS (the others say theirs, or carry no
        positions).
    subject : str
        Every file's subject ("": found as the module docstring says).
    subject_pattern : str
        A regular expression whose first group in a file's stem is its subject (files
        directly in the folder read, where nothing else names one).
    joints : tuple of str
        The channels to keep, by name, in this order (empty: the reader's choice).
    max_gap : int
        Longest run of missing frames of a channel interpolated; longer ones are held and
        marked missing.
    """

    section = "source"
    frame_rate: float = 0.0
    units: str = ""
    subject: str = ""
    subject_pattern: str = r"^([^_\-\s]+)"
    joints: tuple[str, ...] = ()
    max_gap: int = 30

    def check(self) -> None:
        if not (self.frame_rate == 0 or 0.1 <= self.frame_rate <= 100_000):
            raise ValueError(f"frame_rate: must be 0.1 to 100000 frames per second (0: the "
                             f"file's), got {self.frame_rate:g}")
        if self.units and self.units not in LENGTH_UNITS:
            raise ValueError(f"units: one of {', '.join(LENGTH_UNITS)}, got {self.units!r}")
        if not 0 <= self.max_gap <= 100_000:
            raise ValueError(f"max_gap: must be in [0, 100000] frames, got {self.max_gap}")
        try:
            pattern = re.compile(self.subject_pattern)
        except re.error as exc:
            raise ValueError(f"subject_pattern: not a regular expression ({exc})") from None
        if pattern.groups < 1:
            raise ValueError("subject_pattern: needs a group, e.g. '^([^_]+)'")
        if len(set(self.joints)) != len(self.joints):
            raise ValueError(f"joints: each once, got {list(self.joints)}")

    def given(self) -> list[str]:
        """The options set to other than their default (what a reader must read)."""
        default = ReadOptions()
        return [f for f in self.__dataclass_fields__ if getattr(self, f) != getattr(default, f)]

    def refuse_unread(self, unread, why: str) -> None:
        """ValueError naming the first option of `unread` that is set: it would be taken
        and never used (`why`: the format, and what it goes by instead)."""
        for key in self.given():
            if key in unread:
                raise ValueError(f"{key}: {why} never reads it")


@dataclass(frozen=True)
class SourceFile:
    """One file of a source: its path, its path below the folder read (for its id), and
    what a manifest says of it (subject, frame rate; "" and 0 where it says nothing)."""

    path: Path
    relative: str
    subject: str = ""
    frame_rate: float = 0.0


def read_manifest(path: Path) -> list[SourceFile]:
    """The files a manifest lists (see the module docstring)."""
    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a manifest ({str(exc).splitlines()[0]})") from None
    table.columns = [str(c).strip() for c in table.columns]
    if "path" not in table.columns:
        raise ValueError(f"{path}: a manifest needs a 'path' column (the files to read)")
    out = []
    for i, row in table.iterrows():
        rel = str(row["path"]).strip()
        if not rel:
            raise ValueError(f"{path}: row {i + 2}: path is blank")
        rate = 0.0
        if str(row.get("frame_rate", "")).strip():
            try:
                rate = float(row["frame_rate"])
            except ValueError:
                rate = float("nan")
            if not (0 < rate <= 100_000):
                raise ValueError(f"{path}: row {i + 2}: frame_rate {row['frame_rate']!r} is "
                                 "not a positive number up to 100000")
        f = (path.parent / rel)
        out.append(SourceFile(f, Path(rel).as_posix(), str(row.get("subject", "")).strip(),
                              rate))
    if not out:
        raise ValueError(f"{path}: the manifest lists no files")
    return out


def source_files(source, suffixes: tuple[str, ...], what: str) -> list[SourceFile]:
    """The files of a source (see the module docstring): a file of the format, a folder
    of them, or a manifest (a CSV with a 'path' column)."""
    source = Path(source)
    if source.is_dir():
        found = sorted(p for p in source.rglob("*") if any(
            p.name.lower().endswith(s) for s in suffixes) and not p.is_dir())
        for p in found:  # named, not skipped: a file of the format that cannot be read
            if p.is_symlink() and not p.exists():
                raise ValueError(f"{p}: a symbolic link that loops or points nowhere")
            if not p.is_file():
                raise ValueError(f"{p}: not a regular file (a FIFO, socket or device); give "
                                 "it alone as the source to read it")
        if not found:
            raise ValueError(f"{source}: no {what} files ({', '.join(suffixes)}) below it")
        return [SourceFile(p, p.relative_to(source).as_posix()) for p in found]
    if not source.exists():
        if source.is_symlink():
            raise ValueError(f"{source}: a symbolic link that loops or points nowhere")
        raise ValueError(f"{source}: missing")
    if source.suffix.lower() == ".csv" and ".csv" not in suffixes:
        return read_manifest(source)
    if source.suffix.lower() == ".csv":  # a table format: a manifest has a 'path' column
        try:
            head = pd.read_csv(source, nrows=0).columns
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError):
            head = []
        if "path" in [str(c).strip() for c in head]:
            return read_manifest(source)
    if not any(source.name.lower().endswith(s) for s in suffixes):
        raise ValueError(f"{source}: not a {what} file ({', '.join(suffixes)}), a folder of "
                         "them or a manifest")
    return [SourceFile(source, source.name)]


def unique(take: Take, f: SourceFile, seen: dict) -> Take:
    """`take`, its id noted in `seen`; ValueError where another file gave the same id."""
    if take.id in seen:
        raise ValueError(f"{f.path}: its recording id {take.id!r} is that of "
                         f"{seen[take.id]} too (name the subjects, or files apart)")
    seen[take.id] = f.path
    return take


def subject_of(f: SourceFile, opts: ReadOptions, own: str = "") -> str:
    """A file's subject (the rule of the module docstring); `own` is what the format says."""
    if opts.subject:
        return opts.subject
    if f.subject:
        return f.subject
    parts = Path(f.relative).parts
    if len(parts) > 1:
        return parts[0]
    if own:
        return own
    m = re.search(opts.subject_pattern, Path(f.relative).name.split(".")[0])
    return (m.group(1) if m and m.groups() and m.group(1) else Path(f.relative).stem)


def frame_rate_of(f: SourceFile, opts: ReadOptions, in_file: float | None,
                  usual: float | None = None) -> float:
    """A file's frame rate: the option, else the manifest's, else the file's, else the
    format's usual one; ValueError naming the file where there is none."""
    for rate in (opts.frame_rate, f.frame_rate, in_file or 0.0, usual or 0.0):
        if rate and rate > 0:
            return float(rate)
    raise ValueError(f"{f.path}: the file says no frame rate: give one (--frame-rate, or "
                     "frame_rate in the source or the manifest)")


@dataclass(frozen=True)
class DatasetSpec:
    """What a data set of one movement from one-repetition files needs besides the
    reading options: its name, segment names, the segment signal and event rule, and
    the share of files that must be segmented."""

    action: str
    segment_names: tuple[str, ...]
    signal: SegmentSignal = SegmentSignal()
    phase_rule: PhaseRule | None = None
    min_share: float = 1.0


class Reader:
    """One format (subclasses set the class attributes and `take`).

    Attributes
    ----------
    name : str
        The format's name (``wooedtw ingest --format NAME``, ``source: NAME``).
    summary : str
        One line for ``--help`` and the docs.
    suffixes : tuple of str
        The endings of its files in a folder (lower case).
    options : type of Settings, optional
        Its own options besides `ReadOptions` (a source's ``options`` mapping).
    usual_rate : float, optional
        The frame rate of files that carry none.
    unread : tuple of str
        The `ReadOptions` the format never reads (refused when set, never ignored).
    default_signal : str
        The `SegmentSignal` preset a data set's segments come from where none is named.
    """

    name = ""
    summary = ""
    suffixes: tuple[str, ...] = ()
    #: whether `take` keeps only `ReadOptions.joints` itself (else `takes` selects them)
    selects_joints = False
    options: type | None = None
    usual_rate: float | None = None
    default_signal = "pelvis"
    #: only C3D files may lack their length unit
    unread: tuple[str, ...] = ("units",)

    def check_options(self, opts: ReadOptions) -> None:
        """ValueError naming an option set that this format never reads."""
        opts.refuse_unread(self.unread, f"format {self.name}")

    def own_options(self, values: Mapping | None, where: str = "options"):
        """The format's own options from a mapping (ValueError naming a bad key)."""
        if self.options is None:
            if values:
                raise ValueError(f"{where}: format {self.name} takes no options of its own, "
                                 f"got {sorted(values)}")
            return None
        return self.options.from_dict(values or {}, where)

    def files(self, source) -> list[SourceFile]:
        return source_files(source, self.suffixes, self.name)

    def take(self, f: SourceFile, opts: ReadOptions, own) -> Take:
        """The take of one file."""
        raise NotImplementedError

    def file_takes(self, f: SourceFile, opts: ReadOptions, own) -> list[Take]:
        """The takes of one file: its `take`, or several where a format holds many
        recordings in one file (a package of videos' landmarks)."""
        return [self.take(f, opts, own)]

    def takes(self, source, opts: ReadOptions | None = None, own=None,
              progress: Progress | None = None) -> list[Take]:
        """Every take of a source, with progress per file; take ids must be unique."""
        opts = opts or ReadOptions()
        self.check_options(opts)
        files = self.files(source)
        out, seen = [], {}
        for count, f in enumerate(files, start=1):
            for t in self.file_takes(f, opts, own):
                if opts.joints and not self.selects_joints:
                    t = t.selected(opts.joints)
                out.append(unique(t, f, seen))
            if progress is not None:
                progress(count, len(files))
        return out

    def annotation_rows(self, source, take: Take):
        """A format that comes with its annotations (physio-imu): the annotation table of
        `take` as (path, rows, AnnotationFormat, label where rows have none, type names),
        or None."""
        return None

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress: Progress | None = None,
                report: Callable[[str], None] | None = None) -> Dataset:
        """A data set of one movement from files holding one repetition each."""
        raise ValueError(f"format {self.name}: its files are whole recordings; give an "
                         "annotation table to cut executions from them (--annotations)")
