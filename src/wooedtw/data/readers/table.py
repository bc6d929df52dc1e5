"""Plain tables in: a long table of quaternions per recording, frame and joint."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..recording import Dataset, Recording
from ..rotations import fill_gaps
from ..takes import Take, take_id
from .base import DatasetSpec, Reader, ReadOptions, frame_rate_of


def read_table(path: str | Path, action: str, segment_names: Sequence[str],
               frame_rate: float, max_gap: int = 30) -> Dataset:
    """`table_recordings` as a data set: every recording one repetition, the table's
    `segment` column (each frame's segment name) required."""
    joint_names, rows = table_recordings(path, max_gap, segment_names)
    recs = [Recording(rid, q, seg, subject, frame_rate, Path(path).name)
            for rid, subject, q, seg in rows]
    return Dataset(action, joint_names, tuple(segment_names), tuple(recs))


def table_recordings(path: str | Path, max_gap: int = 30,
                     segment_names: Sequence[str] | None = None):
    """The recordings of a long table (CSV or Parquet) with columns ``recording, subject,
    frame, joint, w, x, y, z`` and, given `segment_names`, ``segment`` (each frame's
    segment name): one row per recording, frame and joint. Returns the joint names and
    per recording (id, subject, rotations (T, K, 4), segment indices or None); missing
    quaternions (empty cells) are interpolated up to `max_gap`."""
    path = Path(path)
    try:
        t = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except ImportError:
        raise ValueError(f"{path}: reading Parquet needs pyarrow (pip install "
                         "'wooedtw[parquet]')") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable table ({' '.join(str(exc).split())})") from None
    need = ["recording", "subject", "frame", "joint", "w", "x", "y", "z"]
    if segment_names is not None and "segment" not in t.columns:
        need.append("segment")
    missing = [c for c in need if c not in t.columns]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}")
    if t.empty:
        raise ValueError(f"{path}: a header and no rows")
    for c in "wxyz":
        if not pd.api.types.is_numeric_dtype(t[c]):
            bad = t.loc[pd.to_numeric(t[c], errors="coerce").isna() & t[c].notna(), c]
            raise ValueError(f"{path}: column {c!r} holds non-numbers, e.g. {bad.iloc[0]!r}")
    for col in ("frame",):
        frame = pd.to_numeric(t[col], errors="coerce")
        if frame.isna().any() or not (frame == frame.round()).all():
            row = int(np.flatnonzero(frame.isna() | (frame != frame.round()))[0])
            raise ValueError(f"{path}: row {row + 2}: frame {t[col].iloc[row]!r} is not a "
                             "whole number")
    blank = t["recording"].isna() | t["joint"].isna() | t["subject"].isna()
    if blank.any():
        raise ValueError(f"{path}: row {int(np.flatnonzero(blank)[0]) + 2}: a blank "
                         "recording, subject or joint")
    dup = t.duplicated(["recording", "frame", "joint"], keep="first")
    if dup.any():
        row = int(np.flatnonzero(dup)[0])
        r = t.iloc[row]
        raise ValueError(f"{path}: row {row + 2} repeats recording {r.recording!r} frame "
                         f"{r.frame} joint {r.joint!r}")
    joint_names = tuple(dict.fromkeys(t["joint"].astype(str)))
    out = []
    for rid, g in t.groupby("recording", sort=True):
        g = g.sort_values(["frame", "joint"])
        frames = np.sort(g["frame"].unique())
        if not np.array_equal(frames, np.arange(frames.size)):
            raise ValueError(f"{path}: recording {rid}: frames must run 0..N-1 without holes")
        wide = g.pivot(index="frame", columns="joint", values=list("wxyz"))
        try:
            q = np.stack([wide[c][list(joint_names)].to_numpy() for c in "wxyz"], axis=-1)
        except KeyError as exc:
            raise ValueError(f"{path}: recording {rid}: joint {exc} missing") from None
        q, _ = fill_gaps(q, max_gap, f"{path}: recording {rid}")
        q /= np.linalg.norm(q, axis=-1, keepdims=True)
        if segment_names is None or "segment" not in g.columns:
            out.append((str(rid), str(g["subject"].iloc[0]), q, None))
            continue
        unknown = sorted(set(g["segment"].astype(str)) - set(segment_names))
        if unknown:
            raise ValueError(f"{path}: recording {rid}: unknown segments {unknown}")
        per_frame = g.groupby("frame")["segment"]
        if (per_frame.nunique() > 1).any():
            frame = int((per_frame.nunique() > 1).idxmax())
            raise ValueError(f"{path}: recording {rid}: frame {frame} has several segments")
        labels = per_frame.first().astype(str)
        seg = np.array([list(segment_names).index(s) for s in labels])
        out.append((str(rid), str(g["subject"].iloc[0]), q, seg))
    return joint_names, out




class TableReader(Reader):
    """A long table of quaternions: every recording in it a take."""

    name = "table"
    summary = ("a long table (CSV or Parquet) of quaternions: recording, subject, frame, "
               "joint, w, x, y, z (and segment, for one-repetition data sets)")
    suffixes = (".csv", ".parquet")

    def takes(self, source, opts: ReadOptions | None = None, own=None, progress=None):
        opts = opts or ReadOptions()
        self.check_options(opts)
        out = []
        files = self.files(source)
        for count, f in enumerate(files, start=1):
            names, rows = table_recordings(f.path, opts.max_gap)
            for rid, subject, q, _ in rows:
                who = opts.subject or subject
                t = Take(take_id(who, rid), who, q, frame_rate_of(f, opts, None), names, (),
                         f"{f.path} recording {rid}")
                out.append(t.selected(opts.joints) if opts.joints else t)
            if progress is not None:
                progress(count, len(files))
        ids = [t.id for t in out]
        if len(set(ids)) != len(ids):
            dup = next(i for i in ids if ids.count(i) > 1)
            raise ValueError(f"{source}: recording id {dup!r} twice (recordings of several "
                             "tables: name them apart)")
        return out

    def dataset(self, source, spec: DatasetSpec, opts: ReadOptions | None = None, own=None,
                progress=None, report=None) -> Dataset:
        opts = opts or ReadOptions()
        files = self.files(source)
        if len(files) != 1:
            raise ValueError(f"{source}: a table data set is one table file")
        rate = frame_rate_of(files[0], opts, None)
        return read_table(files[0].path, spec.action, spec.segment_names, rate, opts.max_gap)
