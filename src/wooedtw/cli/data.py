"""Commands that make data sets: ``synth``, ``synth-imu``, ``ingest``, ``repetitions``."""

from __future__ import annotations

from pathlib import Path

from .._messages import progress, say
from ._common import FORMATS, _kv, _read_options, _reading, _reading_args, command


def _table_format_args(sp, table: str) -> None:
    """How an annotation table numbers its frames and names its columns."""
    sp.add_argument("--first-frame", type=int, default=0, choices=[0, 1],
                    help=f"{table}: the number of a recording's first frame")
    sp.add_argument("--end", choices=["exclusive", "inclusive"], default="exclusive",
                    help=f"{table}: whether the end frame belongs to the execution")
    sp.add_argument("--columns", nargs="+", default=[], metavar="OURS=THEIRS",
                    help=f"{table}: the table's own column names, e.g. start=first_frame "
                         "label=action")


def add_parsers(sub) -> None:
    """synth, ingest, repetitions, synth-imu."""
    s = command(sub, "synth", "generate the synthetic squat data set",
                "wooedtw synth data/squat --set n_subjects=10")
    s.add_argument("out", type=Path, help="data set folder to write")
    s.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE", help="a SquatConfig setting (JSON value)")

    g = command(sub, "ingest", "read real recordings: a data set of one-repetition files, or "
                "with --annotations executions and sessions of whole ones",
                "wooedtw ingest --format ui-prmd ../shared/data/ui-prmd data/m01 "
                "--movement m01")
    g.add_argument("--format", required=True, choices=FORMATS,
                   help="the files' format (docs/data.md lists what each reads)")
    g.add_argument("source", type=Path, help="a file, a folder (every file of the format "
                   "below it) or a manifest CSV (columns path, optional subject, frame_rate)")
    g.add_argument("out", type=Path, help="folder to write: a data set, or with "
                   "--annotations executions/<label>/ and sessions/<recording>/")
    _reading_args(g)
    g.add_argument("--annotations", type=Path,
                   help="an annotation table of whole recordings (recording, start, end, "
                        "label, optional type and side; frames or start_s/end_s seconds): "
                        "cut them into executions (one data set per label) and sessions "
                        "with frame truth")
    _table_format_args(g, "--annotations")
    g.add_argument("--signals", type=Path, help="--annotations: a YAML or JSON file of a "
                   "segment signal per label (e.g. KneeRaise: {markers: [lfemur], axis: y, "
                   "side: either}); default: the turn of the channel that turns most")
    g.add_argument("--label", help="--annotations: the action of a table with no label "
                   "column")
    g.add_argument("--action", help="the motor action's name (one-repetition data sets)")
    g.add_argument("--segments", nargs="+", help="ordered segment names (bvh, table)")
    g.add_argument("--signal", type=_kv, action="append", default=[], metavar="KEY=VALUE",
                   help="segment signal setting of a one-repetition data set (ui-prmd, c3d, "
                        "asf-amc), e.g. markers='[\"RANK\"]', side=either, preset=pelvis; "
                        "default: the format's (pelvis height; asf-amc: the root's)")
    g.add_argument("--one-side", action="store_true",
                   help="mirror the recordings of the less common leading side (a movement "
                        "done with either limb); each recording's side goes in the manifest")
    g.add_argument("--min-share", type=float, default=1.0,
                   help="share of recordings that must be segmented")
    g.add_argument("--exercise", type=int, default=None,
                   help="physio-imu: one exercise (1-8) as the data set's own layout "
                        "(dataset, templates from the template sessions, sessions)")
    g.add_argument("--found-templates", type=int, default=0, metavar="N",
                   help="physio-imu: also N more executions per type from each template "
                        "session, found from its annotated one")
    g.add_argument("--force", action="store_true",
                   help="write into a folder that holds other data (other files, or "
                        "another kind of ingest), replacing what it holds")

    rp = command(sub, "repetitions", "the repetitions inside labelled segments (a label per "
                 "bout of an exercise), found by a signal per label: an annotation table for "
                 "ingest --annotations",
                 "wooedtw repetitions --format asf-amc cmu/amc cmu/segments.csv reps.csv "
                 "--signals signals.yaml")
    rp.add_argument("--format", required=True, choices=FORMATS, help="the recordings' format")
    rp.add_argument("source", type=Path, help="the recordings (file, folder or manifest)")
    rp.add_argument("segments", type=Path, help="the segment table (recording, start, end, "
                    "label; as an annotation table)")
    rp.add_argument("out", type=Path, help="annotation table to write (CSV)")
    _reading_args(rp)
    rp.add_argument("--signals", type=Path, required=True, help="YAML or JSON: per label "
                    "its signal (e.g. Squat: {preset: root height}; KneeRaise: {markers: "
                    "[lfemur], axis: y, direction: rise, side: either}); other labels are "
                    "left out")
    _table_format_args(rp, "the segment table")
    rp.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a RepetitionRule setting (height, prominence, "
                                              "min_gap_s, leave, rest)")

    si = command(sub, "synth-imu", "write a folder of IMU recordings as a user brings them "
                 "(raw counts, jittery stamps, a label file per session), for "
                 "docs/own-recordings.md's walk", "wooedtw synth-imu my-imu --seed 7")
    si.add_argument("out", type=Path, help="folder to write: out/recordings/ and out/labels/")
    si.add_argument("--seed", type=int, default=7, help="seeds every random choice")


def _synth(args) -> int:
    from ..data.files import writable_parent
    from ..data.recording import save
    from ..data.synth import SquatConfig, generate

    writable_parent(args.out, folder=True)  # before the work
    cfg = SquatConfig.from_dict(dict(args.settings), "--set")
    ds = generate(cfg, progress=progress("synth"))
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _synth_imu(args) -> int:
    from ..data.files import writable_parent
    from ..data.synth_imu import write_recordings

    writable_parent(args.out, folder=True)
    write_recordings(args.out, seed=args.seed)
    print(f"wrote {args.out / 'recordings'} and {args.out / 'labels'}: 4 sessions of "
          "subjects p1, p2, 3 exercises")
    return 0


def _ingest(args) -> int:
    from ..data.files import replaceable, writable_parent
    from ..data.readers import DatasetSpec
    from ..data.recording import save
    from ..data.segmenting import SegmentSignal
    from ..data.skeleton import SQUAT_SEGMENTS

    writable_parent(args.out, folder=True)  # before the work
    exercise = args.format == "physio-imu" and args.exercise is not None
    annotated = args.annotations is not None or args.format == "physio-imu"
    kind = "exercise" if exercise else "annotated" if annotated else "dataset"
    other = replaceable(args.out, kind, args.force, say)
    if exercise:
        return _ingest_physio(args, other)
    if args.found_templates:
        raise ValueError("--found-templates: only with --format physio-imu --exercise E")
    r, opts, own = _reading(args)
    if annotated:
        return _ingest_annotated(args, r, opts, own)
    segments = tuple(args.segments) if args.segments else SQUAT_SEGMENTS
    spec = DatasetSpec(args.action or getattr(own, "movement", "") or "action", segments,
                       SegmentSignal.from_dict(dict(args.signal), r.default_signal),
                       min_share=args.min_share)
    ds = r.dataset(args.source, spec, opts, own, progress=progress("ingest"), report=say)
    if args.one_side:
        from ..data.sides import to_one_side_said

        ds = to_one_side_said(ds, ds.action)
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _ingest_annotated(args, r, opts, own) -> int:
    """Whole recordings and an annotation table: executions and sessions."""

    from ..data.annotated_takes import read_annotated, write_annotated
    from ..data.annotations import AnnotationFormat

    fmt = AnnotationFormat.from_dict({"first_frame": args.first_frame, "end": args.end,
                                      "columns": list(args.columns)}, "--annotations")
    signals = _signals(args.signals)
    datasets, sessions = read_annotated(args.format, args.source, args.annotations, opts,
                                        own.as_dict() if own is not None else None, fmt,
                                        signals, label=args.label,
                                        progress=progress("read"), say=say)
    write_annotated(datasets, sessions, args.out)
    n = sum(len(d) for d in datasets.values())
    print(f"wrote {args.out}: {n} executions of {', '.join(datasets)} "
          f"({', '.join(f'{k} {len(d)}' for k, d in datasets.items())}) in "
          f"{len(sessions)} sessions")
    return 0


def _ingest_physio(args, other: bool) -> int:
    """One exercise of the physio-imu layout: its executions, the templates of its
    template sessions and its test sessions (OUT/dataset, OUT/templates, OUT/sessions);
    `other`: OUT holds other data, replaced as a whole (--force)."""
    import shutil

    from ..data.imu import ImuRepresentation
    from ..data.readers import ReadOptions, physio_imu

    what = "ingest --format physio-imu --exercise"
    _read_options(args, ReadOptions.__dataclass_fields__, what)  # its layout says them all
    for option, given in (("--annotations", args.annotations is not None),
                          ("--label", args.label is not None),
                          ("--signals", args.signals is not None),
                          ("--action", args.action is not None),
                          ("--segments", args.segments is not None),
                          ("--signal", bool(args.signal)),
                          ("--one-side", args.one_side)):
        if given:
            raise ValueError(f"{option}: {what} never reads it (the layout's own files say "
                             "the exercise's executions, actions and segments)")
    rep = ImuRepresentation.from_dict(dict(args.representation) | dict(args.option),
                                      "--representation")
    if not 0 <= args.found_templates <= 10:
        raise ValueError(f"--found-templates: a count of executions per type in 0-10, got "
                         f"{args.found_templates}")
    ds, tm, sessions = physio_imu.read_exercise(args.source, args.exercise, rep,
                                                progress=say, found=args.found_templates)
    if other:  # the other kinds are written in place of the folder as a whole
        shutil.rmtree(args.out)
    physio_imu.write_exercise(ds, tm, sessions, args.out / "dataset",
                              args.out / "templates", args.out / "sessions")
    print(f"wrote {args.out}: {len(ds)} executions of {len(ds.subjects)} subjects, "
          f"{len(tm)} templates, {len(sessions)} sessions")
    return 0


def _signals(path: Path | None) -> dict:
    """Per label a `SegmentSignal`, from a YAML or JSON file (--signals)."""
    import yaml

    from ..data.segmenting import SegmentSignal

    if path is None:
        return {}
    try:
        doc = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: missing (--signals)") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, expected a signals file") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not YAML or JSON ({' '.join(str(exc).split())[:80]})"
                         ) from None
    if not isinstance(doc, dict) or not doc:
        raise ValueError(f"{path}: expected a mapping of label -> signal settings")
    out = {}
    for label, d in doc.items():
        try:
            out[str(label)] = SegmentSignal.from_dict(d)
        except (TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f"{path}: {label}: {exc}") from None
    return out


def _repetitions(args) -> int:
    import pandas as pd

    from ..data.annotations import (
        AnnotationFormat,
        annotations_of,
        read_table,
        split_by_recording,
    )
    from ..data.files import atomic_write_csv, writable_parent
    from ..data.repetitions import RepetitionRule, split_segments

    writable_parent(args.out)
    signals = _signals(args.signals)
    rule = RepetitionRule.from_dict(dict(args.settings), "--set")
    fmt = AnnotationFormat.from_dict({"first_frame": args.first_frame, "end": args.end,
                                      "columns": list(args.columns)}, "--segments")
    r, opts, own = _reading(args)
    takes = r.takes(args.source, opts, own, progress("read"))
    table = read_table(args.segments, fmt)
    aliases = {t.id: tuple({t.id, Path(t.source).name, Path(t.source).stem}) for t in takes}
    parts = split_by_recording(args.segments, table, aliases)
    out = []
    for t in takes:
        if t.id not in parts:
            continue
        n = annotations_of(args.segments, parts[t.id], t.n_frames, t.frame_rate, fmt,
                           warn=say)
        segs = pd.DataFrame({"first": n.first, "last": n.last, "label": n.label})
        out.append(split_segments(t, segs, signals, rule, say))
    reps = pd.concat(out, ignore_index=True) if out else pd.DataFrame()
    if reps.empty:
        raise ValueError(f"{args.segments}: no repetitions found (labels with a signal: "
                         f"{', '.join(signals)})")
    atomic_write_csv(args.out, reps)
    counts = reps.groupby("label").size()
    print(f"wrote {args.out}: {len(reps)} repetitions ("
          f"{', '.join(f'{k} {v}' for k, v in counts.items())}) in {reps.recording.nunique()} "
          "recordings")
    return 0
