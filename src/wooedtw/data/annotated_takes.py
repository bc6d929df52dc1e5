"""Continuous recordings in, for every format: whole recordings (takes, from any reader
of `wooedtw.data.readers`) and an annotation table (`wooedtw.data.annotations`) become the
executions of each label (data sets, for templates, folds and CMA-ES) and the sessions
with frame truth (`wooedtw.data.cutting.cut`), in one folder (`write_annotated`):
what ``wooedtw ingest --annotations`` and a workflow source with ``annotations`` do.

Each label is the folder ``executions/<name>`` (`label_folders`): letters and digits of
any script, '.', '_' and '-' kept, any other run of characters one '_'. Two labels that
would share a folder (``a/b`` and ``a b``; ``Squat`` and ``squat``, which a file system
that ignores case cannot keep apart), and a label that names no folder of its own (``.``,
``..``, only punctuation, a control character), are refused before any work."""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable, Mapping
from pathlib import Path

import pandas as pd

from .annotations import (
    AnnotationFormat,
    Annotations,
    annotations_of,
    read_table,
    split_by_recording,
    table_labels,
)
from .cutting import cut
from .files import folder_in_place
from .readers import reader
from .recording import Dataset, save
from .segmenting import PhaseRule
from .sessions import Session, save_session


def read_annotated(fmt: str, source, annotations=None, opts=None, own: Mapping | None = None,
                   table_format=None, signals: Mapping | None = None,
                   rule: PhaseRule | None = None, min_range: float = 5.0,
                   label: str | None = None,
                   progress: Callable[[int, int], None] | None = None,
                   say: Callable[[str], None] | None = None
                   ) -> tuple[dict[str, Dataset], dict[str, Session]]:
    """Whole recordings of any format (`wooedtw.data.readers`) and an annotation table
    (`wooedtw.data.annotations`; or a folder of label files, each named as its recording;
    a format with its own, physio-imu, needs none) cut into executions and sessions
    (`cut`). `label` names the action of a table without a label
    column; `say` hears of executions clipped at a recording's end."""
    r = reader(fmt)
    table_format = table_format or AnnotationFormat()
    table = None
    if annotations is not None and not Path(annotations).is_dir():
        table = read_table(annotations, table_format)  # its labels before the work
        if "label" in table.columns:
            try:
                label_folders(set(table_labels(annotations, table)))
            except ValueError as exc:
                msg = str(exc)
                raise ValueError(msg if msg.startswith(str(annotations))
                                 else f"{annotations}: {msg}") from None
    takes = r.takes(source, opts, r.own_options(own), progress)
    notes: dict[str, Annotations] = {}
    aliases = {}
    for t in takes:
        p = Path(str(t.source).split(" recording ")[0])
        names = {t.id, p.name, p.stem, p.name.split(".")[0]}
        aliases[t.id] = tuple(n for n in names if n)
    if annotations is not None and Path(annotations).is_dir():
        # a folder of label files, each named as its recording (labels/p1_s1.csv)
        files = {f.name.split(".")[0]: f for f in sorted(Path(annotations).glob("*.csv"))}
        if not files:
            raise ValueError(f"{annotations}: no .csv label files in the folder")
        for t in takes:
            f = next((files[n] for n in aliases[t.id] if n in files), None)
            if f is not None:
                notes[t.id] = annotations_of(f, read_table(f, table_format), t.n_frames,
                                             t.frame_rate, table_format, label, warn=say,
                                             times=t.times)
        named = {n for t in takes for n in aliases[t.id]}
        stray = [f for n, f in files.items() if n not in named]
        if stray:
            raise ValueError(f"{stray[0]}: a label file named for no recording read "
                             f"({', '.join(sorted(aliases)[:4])}"
                             f"{' ...' if len(aliases) > 4 else ''})")
    elif annotations is not None:
        for tid, rows in split_by_recording(annotations, table, aliases).items():
            t = next(x for x in takes if x.id == tid)
            notes[tid] = annotations_of(annotations, rows, t.n_frames, t.frame_rate,
                                        table_format, label, warn=say, times=t.times)
    else:
        for t in takes:
            got = r.annotation_rows(source, t)
            if got is not None:
                path, rows, tf, lab, types = got
                notes[t.id] = annotations_of(path, rows, t.n_frames, t.frame_rate, tf, lab,
                                             types, warn=say)
        if not notes:
            raise ValueError(f"{source}: format {fmt} comes with no annotations: give an "
                             "annotation table (--annotations)")
    notes = {k: v for k, v in notes.items() if len(v)}
    label_folders({x for v in notes.values() for x in v.label})  # before the work
    return cut(takes, notes, rule, min_range, signals, say,
               (opts.max_gap if opts is not None else 30))


def write_annotated(datasets: Mapping[str, Dataset], sessions: Mapping[str, Session],
                    out) -> Path:
    """`read_annotated`'s results in one folder, written atomically: ``executions/<label>``
    (a data set per label), ``sessions/<recording>`` (`save_session`) and
    ``executions.csv`` (every execution: id, label, recording, subject, frames, type,
    side, how its segments were found)."""
    out = Path(out)
    with folder_in_place(out) as tmp:
        rows = []
        folders = label_folders(datasets)
        for label, ds in datasets.items():
            save(ds, tmp / "executions" / folders[label])
            for r in ds:
                rows.append({"execution": r.id, "label": label, "subject": r.subject,
                             "frames": r.n_frames, "type": r.execution, "side": r.side,
                             "segments": r.source.rsplit(" ", 1)[-1], "source": r.source})
        for tid, s in sessions.items():
            save_session(s, tmp / "sessions" / tid)
        pd.DataFrame(rows).to_csv(tmp / "executions.csv", index=False)
    return out


#: a folder name's longest, in bytes (most file systems: 255)
MAX_NAME = 200


def label_folders(labels) -> dict[str, str]:
    """Each label's folder name under ``executions/``, one to one (see the module
    docstring); ValueError naming the label(s) otherwise."""
    out: dict[str, str] = {}
    seen: dict[str, str] = {}
    for label in sorted(labels):
        bad = next((c for c in label if unicodedata.category(c) in ("Cc", "Cs")), None)
        if bad is not None:
            raise ValueError(f"label {label!r}: holds the control character U+{ord(bad):04X} "
                             "(no folder name)")
        name = re.sub(r"[^\w.-]+", "_", unicodedata.normalize("NFC", label)).strip("_")
        if name in ("", ".", "..") or not any(c.isalnum() for c in name):
            raise ValueError(f"label {label!r}: no letter or digit to name its folder "
                             "executions/<label> (rename it)")
        if len(name.encode()) > MAX_NAME:
            raise ValueError(f"label {label[:40]!r}...: longer than a folder name can be "
                             f"({len(name.encode())} bytes, at most {MAX_NAME})")
        other = seen.get(name.casefold())
        if other is not None:
            raise ValueError(f"labels {other!r} and {label!r} would both be the folder "
                             f"executions/{out[other]} (rename one)")
        seen[name.casefold()] = label
        out[label] = name
    return out
