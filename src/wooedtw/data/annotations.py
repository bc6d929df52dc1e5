"""Annotation tables: where in a continuous recording each execution lies.

One CSV with a row per execution (or per labelled segment, `wooedtw.data.repetitions`
splits those): its first and last frame, or its start and end in seconds, its label (the
action), and optionally its execution type, its side and the recording it lies in. The
columns, by name (any order, other columns ignored):

- ``recording``: the take's id or its file's name or stem (needed when a table covers
  several takes; one take's table may leave it out);
- ``start`` and ``end`` in frames, or ``start_s`` and ``end_s`` in seconds from the
  take's first frame; frames count from 0 unless `first_frame` is 1, and `end` is
  exclusive unless `end` is ``inclusive`` (`AnnotationFormat`);
- ``label``: the action (a table without one names it with `label`);
- ``type``: the execution type (``correct``, ``too fast``, ...; codes 0, 1, ... with
  `types`); ``side``: the side that led (``left`` / ``right``), kept as the execution's.

A table may give both frames and seconds; they must then agree (within `AGREE_S` or two
frames).

What is refused, in one line naming the file and row: a missing or blank label, a label
holding a control character (a NUL byte, a line break), a start or end that is not a
whole number (seconds: not a number), frames and seconds that disagree, an execution that
ends before it starts, lies past the recording's end or is one frame long, executions
overlapping by more than `max_overlap` frames. An execution that runs past the end by a
little is clipped to the end, with a warning saying by how much.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..settings import Settings
from .files import read_csv

#: how far a row's frames and seconds may disagree (a hand-made table rounds its seconds)
AGREE_S = 0.1


@dataclass(frozen=True)
class Annotations:
    """Executions annotated in one continuous recording: 0-based first frame, last frame
    (inclusive), label (the action), execution type and side ("" where not given), in
    time order."""

    first: np.ndarray
    last: np.ndarray
    label: tuple[str, ...]
    kind: tuple[str, ...] = field(default=())
    side: tuple[str, ...] = field(default=())

    def __len__(self) -> int:
        return len(self.first)

    def select(self, keep: np.ndarray) -> Annotations:
        keep = np.asarray(keep, dtype=bool)
        idx = np.flatnonzero(keep)
        return Annotations(self.first[idx], self.last[idx],
                           tuple(self.label[i] for i in idx),
                           tuple(self.kind[i] for i in idx) if self.kind else (),
                           tuple(self.side[i] for i in idx) if self.side else ())


@dataclass(frozen=True)
class AnnotationFormat(Settings):
    """How an annotation table counts (every field is a config key of a source's
    ``annotations``).

    Attributes
    ----------
    first_frame : int
        The number of a recording's first frame in the table: 0 or 1.
    end : {'exclusive', 'inclusive'}
        Whether the ``end`` frame belongs to the execution (times in seconds are always
        [start, end]).
    max_overlap : int
        Back-to-back executions overlapping by at most this many frames (a hand-made
        boundary off by a frame or two) are trimmed to meet; more is refused.
    max_past_end_s : float
        An execution running past the recording's end by at most this many seconds is
        clipped to it (with a warning); more is refused.
    columns : tuple of str
        The table's own names of the columns, as ``ours=theirs`` (e.g.
        ``start=first_frame_120fps``, ``recording=sequence``).
    """

    section = "annotations"
    first_frame: int = 0
    end: str = "exclusive"
    max_overlap: int = 5
    max_past_end_s: float = 1.0
    columns: tuple[str, ...] = ()

    def check(self) -> None:
        if self.first_frame not in (0, 1):
            raise ValueError(f"first_frame: 0 or 1, got {self.first_frame}")
        if self.end not in ("exclusive", "inclusive"):
            raise ValueError(f"end: exclusive or inclusive, got {self.end!r}")
        if not 0 <= self.max_overlap <= 1000:
            raise ValueError(f"max_overlap: must be in [0, 1000] frames, got "
                             f"{self.max_overlap}")
        if not 0 <= self.max_past_end_s <= 60:
            raise ValueError(f"max_past_end_s: must be in [0, 60] s, got "
                             f"{self.max_past_end_s}")
        ours = {"recording", "start", "end", "start_s", "end_s", "label", "type", "side"}
        for pair in self.columns:
            key, _, theirs = pair.partition("=")
            if key.strip() not in ours or not theirs.strip():
                raise ValueError(f"columns: {pair!r} is not ours=theirs with ours one of "
                                 f"{', '.join(sorted(ours))}")

    def renames(self) -> dict[str, str]:
        """Their column name -> ours."""
        return {theirs.strip(): ours.strip() for ours, _, theirs in
                (p.partition("=") for p in self.columns)}


def read_table(path, fmt: AnnotationFormat | None = None) -> pd.DataFrame:
    """The annotation table as text cells, its columns renamed by `fmt`; ValueError
    naming the file if it cannot be read as a CSV table with a header."""
    path = Path(path)
    table = read_csv(path, "annotation table", dtype=str, keep_default_na=False)
    table.columns = [str(c).strip() for c in table.columns]
    if fmt is not None and fmt.columns:
        renames = fmt.renames()
        missing = sorted(set(renames) - set(table.columns))
        if missing:
            raise ValueError(f"{path}: no column {missing[0]!r} (columns: "
                             f"{', '.join(table.columns)})")
        table = table.rename(columns=renames)
    if len(set(table.columns)) != len(table.columns):
        dup = next(c for c in table.columns if list(table.columns).count(c) > 1)
        raise ValueError(f"{path}: column {dup!r} twice")
    if table.empty:  # an annotation table says where executions are: it has one or more
        raise ValueError(f"{path}: a header and no rows (no executions)")
    return table


def _numbers(path, column: str, cells: pd.Series, whole: bool) -> np.ndarray:
    """A column's cells as whole frame numbers (`whole`) or times in seconds; ValueError
    naming the file, the row and the cell for one that is not."""
    out = []
    for row, text in cells.items():
        try:
            value = float(text)
        except ValueError:
            value = np.nan
        good = (np.isfinite(value) and value == int(value) and abs(value) < 2**53) if whole \
            else (np.isfinite(value) and 0 <= value < 1e7)
        if not good:
            what = "a whole frame number" if whole else "a time in seconds"
            raise ValueError(f"{path}: row {row + 2}: {column} {text!r} is not {what}")
        out.append(int(value) if whole else value)
    return np.array(out, dtype=np.int64 if whole else np.float64)


def table_labels(path, table: pd.DataFrame) -> list[str]:
    """The labels of the rows `table` (of the annotation table `path`), stripped;
    ValueError naming the row of a blank one or one holding a control character."""
    rows = table.index.to_numpy()
    labels = [str(x).strip() for x in table["label"]]
    blank = [i for i, x in enumerate(labels) if not x]
    if blank:
        raise ValueError(f"{path}: row {rows[blank[0]] + 2}: label is blank")
    odd = [i for i, x in enumerate(labels) if any(ord(c) < 32 or ord(c) == 127 for c in x)]
    if odd:
        c = next(c for c in labels[odd[0]] if ord(c) < 32 or ord(c) == 127)
        raise ValueError(f"{path}: row {rows[odd[0]] + 2}: label {labels[odd[0]]!r} "
                         f"holds the control character U+{ord(c):04X}")
    return labels


def annotations_of(path, table: pd.DataFrame, n_frames: int, frame_rate: float,
                   fmt: AnnotationFormat | None = None, label: str | None = None,
                   types: Sequence[str] | None = None,
                   warn: Callable[[str], None] | None = None,
                   times: np.ndarray | None = None) -> Annotations:
    """The executions of one recording of `n_frames` frames at `frame_rate` from the rows
    `table` (of the annotation table `path`; the row numbers in messages are its own).
    Times in seconds go by the frames' time stamps `times` where given (the first frame
    at the first sample at or after the start, the last before the end), else by the
    frame rate."""
    fmt = fmt or AnnotationFormat()
    rows = table.index.to_numpy()
    frames = {"start", "end"} <= set(table.columns)
    seconds = {"start_s", "end_s"} <= set(table.columns)
    if seconds:
        start = _numbers(path, "start_s", table["start_s"], False)
        end = _numbers(path, "end_s", table["end_s"], False)
        if times is not None:
            first = np.searchsorted(times, start - 1e-9).astype(np.int64)
            last = np.searchsorted(times, end - 1e-9).astype(np.int64) - 1
            beyond = end > times[-1] + 1.0 / frame_rate
            last = np.where(beyond, len(times) - 1 + np.round(
                (end - times[-1]) * frame_rate).astype(np.int64) - 1, last)
        else:
            first = np.round(start * frame_rate).astype(np.int64)
            last = np.round(end * frame_rate).astype(np.int64) - 1
    if frames:
        by_s = (first, last) if seconds else None
        first = _numbers(path, "start", table["start"], True) - fmt.first_frame
        last = _numbers(path, "end", table["end"], True) - fmt.first_frame - (
            1 if fmt.end == "exclusive" else 0)
        if by_s is not None:  # both said: they must say the same
            tol = max(2, AGREE_S * frame_rate)
            for col, f, g in (("start", first, by_s[0]), ("end", last, by_s[1])):
                off = np.flatnonzero(np.abs(f - g) > tol)
                if off.size:
                    k = off[0]
                    raise ValueError(
                        f"{path}: row {rows[k] + 2}: {col} {table[col].iloc[k]} and "
                        f"{col}_s {table[col + '_s'].iloc[k]} disagree by "
                        f"{abs(int(f[k] - g[k])) / frame_rate:.3g} s (frame {f[k]} against "
                        f"{g[k]} at {frame_rate:g} frames per second)")
    if not (frames or seconds):
        raise ValueError(f"{path}: needs columns start and end (frames) or start_s and "
                         f"end_s (seconds); it has {list(table.columns)}")
    bad = np.flatnonzero((last < first) | (first < 0))
    if bad.size:
        raise ValueError(f"{path}: row {rows[bad[0]] + 2} ends before it starts (or starts "
                         "before the recording)")
    past = np.flatnonzero(first >= n_frames)
    if past.size:
        raise ValueError(f"{path}: row {rows[past[0]] + 2} starts at frame {first[past[0]]}, "
                         f"past the recording's {n_frames} frames")
    over = last - (n_frames - 1)
    if (over > 0).any():
        k = int(np.argmax(over))
        if over[k] > fmt.max_past_end_s * frame_rate:
            raise ValueError(f"{path}: row {rows[k] + 2} ends {over[k]} frames past the "
                             f"recording's {n_frames} (more than max_past_end_s "
                             f"{fmt.max_past_end_s:g} s)")
        if warn is not None:
            n = int((over > 0).sum())
            warn(f"{path}: {n} execution{'s' * (n > 1)} ran past the recording's "
                 f"{n_frames} frames (by up to {int(over.max())} frames), clipped to its end")
        last = np.minimum(last, n_frames - 1)
    short = np.flatnonzero(last == first)
    if short.size:
        k = short[0]
        raise ValueError(f"{path}: row {rows[k] + 2}: an execution of one frame (frame "
                         f"{first[k]}); an execution has two frames or more")
    if "label" in table.columns:
        labels = table_labels(path, table)
    elif label:
        labels = [label] * len(table)
    else:
        raise ValueError(f"{path}: no 'label' column (name the action)")
    kinds: list[str] = []
    if "type" in table.columns:
        raw = [str(x).strip() for x in table["type"]]
        if types is not None:
            for i, k in enumerate(raw):
                if not (k.isdigit() and int(k) < len(types)):
                    raise ValueError(f"{path}: row {rows[i] + 2}: type {k!r} is not a code "
                                     f"0..{len(types) - 1}")
            kinds = [types[int(k)] for k in raw]
        else:
            kinds = raw
    sides: list[str] = []
    if "side" in table.columns:
        sides = [str(x).strip().lower() for x in table["side"]]
        odd = [i for i, x in enumerate(sides) if x not in ("", "left", "right")]
        if odd:
            raise ValueError(f"{path}: row {rows[odd[0]] + 2}: side {sides[odd[0]]!r} is not "
                             "left or right")
    order = np.argsort(first, kind="stable")
    first, last = first[order], last[order]
    gap = last[:-1] - first[1:] + 1  # frames an execution shares with the next
    if (gap > fmt.max_overlap).any():
        k = int(np.flatnonzero(gap > fmt.max_overlap)[0])
        raise ValueError(f"{path}: executions at frames {first[k]}-{last[k]} and "
                         f"{first[k + 1]}-{last[k + 1]} overlap by {gap[k]} frames")
    last[:-1] = np.where(gap > 0, first[1:] - 1, last[:-1])
    return Annotations(first, last, tuple(labels[i] for i in order),
                       tuple(kinds[i] for i in order) if kinds else (),
                       tuple(sides[i] for i in order) if sides else ())


def read_annotations(path, n_frames: int | None = None, label: str | None = None,
                     types: Sequence[str] | None = None, end_exclusive: bool = True,
                     max_overlap: int = 5, frame_rate: float = 1.0,
                     warn: Callable[[str], None] | None = None) -> Annotations:
    """The annotation table of one recording (`annotations_of`): 0-based frames, `end`
    exclusive unless told otherwise, `label` the action where the table has no label
    column, `types` the names of type codes (0, 1, ...)."""
    table = read_table(path)
    fmt = AnnotationFormat(0, "exclusive" if end_exclusive else "inclusive", max_overlap,
                           0.0 if n_frames is None else AnnotationFormat.max_past_end_s)
    return annotations_of(path, table, 2**62 if n_frames is None else n_frames, frame_rate,
                          fmt, label, types, warn)


def split_by_recording(path, table: pd.DataFrame, takes: Mapping[str, tuple[str, ...]]
                       ) -> dict[str, pd.DataFrame]:
    """The rows of an annotation table per take: `takes` maps each take's id to the names
    its rows may give in ``recording`` (its id, its file's name and stem). A table
    without that column belongs to the one take there is; a row naming no take is
    refused."""
    if "recording" not in table.columns:
        if len(takes) != 1:
            raise ValueError(f"{path}: no 'recording' column, and {len(takes)} recordings "
                             "were read (say which row is of which)")
        return {next(iter(takes)): table}
    owner = {}
    for tid, aliases in takes.items():
        for a in aliases:
            owner.setdefault(a, set()).add(tid)
    out: dict[str, list[int]] = {tid: [] for tid in takes}
    for i, name in table["recording"].items():
        who = owner.get(str(name).strip(), set())
        if len(who) != 1:
            known = ", ".join(sorted(takes)[:6]) + (" ..." if len(takes) > 6 else "")
            why = "names no recording read" if not who else "names several recordings"
            raise ValueError(f"{path}: row {i + 2}: recording {name!r} {why} ({known})")
        out[next(iter(who))].append(i)
    return {tid: table.loc[rows] for tid, rows in out.items() if rows}
