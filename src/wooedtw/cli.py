"""Command line: ``wooedtw <command>``.

Bad input: one line on stderr, exit code 2. Ctrl-C: one line, exit code 130. Anything
else that goes wrong is a bug of ours: one line saying so, exit code 1, and with
``WOOEDTW_TRACEBACK=1`` in the environment the traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

#: the environment variable that shows the traceback of an internal error
TRACEBACK = "WOOEDTW_TRACEBACK"


def _kv(text: str) -> tuple[str, object]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    key, value = text.split("=", 1)
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


#: the formats of `wooedtw.data.readers.READERS` (named here so that `--help` loads none
#: of them; tests/test_readers.py keeps the two lists equal)
FORMATS = ("ui-prmd", "c3d", "asf-amc", "bvh", "table", "imu-table", "physio-imu", "landmarks")


def _reading_args(sp) -> None:
    """The reading options every format takes the same way, and its own."""
    sp.add_argument("--frame-rate", type=float, default=0.0,
                    help="frames per second where the files say none (asf-amc: 120, "
                         "table), or instead of theirs (time stamps that jitter)")
    sp.add_argument("--units", default="", help="length unit of positions where a file "
                    "does not say (c3d without POINT:UNITS): mm, cm, m or in")
    sp.add_argument("--subject", default="", help="every file's subject (default: the "
                    "manifest's, the sub-folder's, the format's, or the file name up to "
                    "its first '_')")
    sp.add_argument("--subject-pattern", default=r"^([^_\-\s]+)",
                    help="regular expression whose first group in a file's name is its "
                         "subject")
    sp.add_argument("--joints", nargs="+", default=[], help="channels to keep, by name, in "
                    "this order")
    sp.add_argument("--max-gap", type=int, default=30, help="longest gap filled (frames)")
    sp.add_argument("--option", type=_kv, action="append", default=[], metavar="KEY=VALUE",
                    help="an option of the format's own (JSON value): ui-prmd movement, "
                         "sensor, correctness, euler, root_height; c3d vectors, origin, "
                         "vector_scale, euler; asf-amc skeleton, heading; bvh heading; "
                         "imu-table and physio-imu the representation (channels, filter, "
                         "reference_unit, lowpass_hz, acc_scale, gyr_scale, mag_scale), "
                         "time_column, acc_unit (m/s^2, g, counts), gyr_unit (rad/s, "
                         "deg/s, counts), acc_factor, gyr_factor; physio-imu part")
    sp.add_argument("--movement", help="ui-prmd: the movement (m01 ... m10); as "
                    "--option movement=...")
    sp.add_argument("--sensor", choices=["vicon", "kinect"],
                    help="ui-prmd: the Vicon or the Kinect recordings")
    sp.add_argument("--correctness", choices=["correct", "incorrect", "both"],
                    help="ui-prmd: its correct executions, its incorrect ones, or both")
    sp.add_argument("--vectors", nargs="+", default=[],
                    help="c3d: markers to align on as vector channels (relative to --origin)")
    sp.add_argument("--origin", nargs="+", default=[],
                    help="c3d: markers whose mean each --vectors marker is taken from")
    sp.add_argument("--representation", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="imu-table, physio-imu: a representation "
                    "setting, e.g. 'channels=[\"acc\",\"gyr\",\"mag\"]' (as --option)")


def _reading(args):
    """The reader, common options and own options of --format and the reading args."""
    from .data.readers import ReadOptions, reader

    r = reader(args.format)
    try:
        opts = ReadOptions.from_dict({"frame_rate": args.frame_rate, "units": args.units,
                                      "subject": args.subject,
                                      "subject_pattern": args.subject_pattern,
                                      "joints": list(args.joints),
                                      "max_gap": args.max_gap}, "option")
    except ValueError as exc:  # name the command-line option, as the user wrote it
        key, _, why = str(exc).partition(": ")
        raise ValueError(f"--{key.split('.', 1)[-1].replace('_', '-')}: {why}") from None
    own = dict(args.option) | dict(args.representation)
    for key in ("movement", "sensor", "correctness"):
        if getattr(args, key, None):
            own[key] = getattr(args, key)
    for key in ("vectors", "origin"):
        if getattr(args, key, None):
            own[key] = list(getattr(args, key))
    return r, opts, r.own_options(own, "--option")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wooedtw", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="time the online aligner and batch evaluator vs peers")
    b.add_argument("--quick", action="store_true", help="small sizes (smoke test)")

    s = sub.add_parser("synth", help="generate the synthetic squat data set")
    s.add_argument("out", type=Path, help="data set folder to write")
    s.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE", help="a SquatConfig setting (JSON value)")

    g = sub.add_parser("ingest", help="read real recordings: a data set of one-repetition "
                       "files, or with --annotations executions and sessions of whole ones")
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
    g.add_argument("--first-frame", type=int, default=0, choices=[0, 1],
                   help="--annotations: the number of a recording's first frame (0 or 1)")
    g.add_argument("--end", choices=["exclusive", "inclusive"], default="exclusive",
                   help="--annotations: whether the end frame belongs to the execution")
    g.add_argument("--columns", nargs="+", default=[], metavar="OURS=THEIRS",
                   help="--annotations: the table's own column names, e.g. "
                        "start=first_frame label=action")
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
                   help="share of recordings that must be segmented (default 1)")
    g.add_argument("--exercise", type=int, default=None,
                   help="physio-imu: one exercise (1-8) as the data set's own layout "
                        "(dataset, templates from the template sessions, sessions)")
    g.add_argument("--found-templates", type=int, default=0, metavar="N",
                   help="physio-imu: also N more executions per type from each template "
                        "session, found from its annotated one (default 0)")

    rp = sub.add_parser("repetitions", help="the repetitions inside labelled segments (a "
                        "label per bout of an exercise), found by a signal per label: an "
                        "annotation table for ingest --annotations")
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
    rp.add_argument("--first-frame", type=int, default=0, choices=[0, 1])
    rp.add_argument("--end", choices=["exclusive", "inclusive"], default="exclusive")
    rp.add_argument("--columns", nargs="+", default=[], metavar="OURS=THEIRS")
    rp.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a RepetitionRule setting (height, prominence, "
                                              "min_gap_s, leave, rest)")

    f = sub.add_parser("folds", help="subject-grouped k-fold split of a data set")
    f.add_argument("dataset", type=Path)
    f.add_argument("out", type=Path, help="CSV to write (recording, subject, fold)")
    f.add_argument("--folds", type=int, default=5)
    f.add_argument("--seed", type=int, default=1)

    def fold_args(sp):
        sp.add_argument("dataset", type=Path)
        sp.add_argument("folds", type=Path, help="folds CSV from 'wooedtw folds'")
        sp.add_argument("--fold", type=int, required=True)

    r = sub.add_parser("reference", help="choose the reference recording of a fold")
    fold_args(r)
    r.add_argument("out", type=Path, help="JSON to write")
    r.add_argument("--choice", default="medoid",
                   help="'medoid', 'medoid-normalised' (by path length) or a recording id")

    w = sub.add_parser("weights", help="joint weights of a fold: variance or CMA-ES")
    fold_args(w)
    w.add_argument("out", type=Path, help="JSON to write")
    w.add_argument("--method", required=True, choices=["variance", "cma"])
    w.add_argument("--reference", type=Path, help="reference JSON (cma)")
    w.add_argument("--history", type=Path, help="CSV of the fitness per iteration (cma)")
    w.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE", help="a CMAConfig setting (JSON value)")

    sc = sub.add_parser("score", help="quality of every method on a fold's test recordings")
    fold_args(sc)
    sc.add_argument("out", type=Path, help="CSV to write")
    sc.add_argument("--reference", type=Path, required=True)
    sc.add_argument("--variance", type=Path, required=True, help="variance weights JSON")
    sc.add_argument("--cma", type=Path, required=True, help="CMA-ES weights JSON")
    sc.add_argument("--fractions", type=float, nargs="+")
    sc.add_argument("--diagonal-weight", type=float, default=2.0)
    sc.add_argument("--methods", nargs="+")

    a = sub.add_parser("aggregate", help="mean and spread over folds of score tables")
    a.add_argument("scores", type=Path, nargs="+")
    a.add_argument("out", type=Path)

    lt = sub.add_parser("latency", help="per-frame update and backtrace times")
    fold_args(lt)
    lt.add_argument("out", type=Path, help="CSV to write")
    lt.add_argument("--reference", type=Path, required=True)
    lt.add_argument("--weights", type=Path, help="weights JSON (default uniform)")
    lt.add_argument("--repeats", type=int, default=3)

    cp = sub.add_parser("compare", help="two finished runs side by side, paired per "
                                        "recording (e.g. two reference choices)")
    cp.add_argument("run_a", type=Path, help="results folder of the first run")
    cp.add_argument("run_b", type=Path, help="results folder of the second run")
    cp.add_argument("actions", nargs="+", help="actions (folders under both)")
    cp.add_argument("--labels", nargs=2, default=["a", "b"], help="names of the two runs")
    cp.add_argument("--out", type=Path, default=None,
                    help="folder for comparison.csv and references.csv")

    rg = sub.add_parser("regress", help="fail if quality fell below a baseline summary")
    rg.add_argument("current", type=Path, help="summary.csv of this run")
    rg.add_argument("baseline", type=Path, help="committed baseline summary.csv")
    rg.add_argument("--tolerance", type=float, default=0.02,
                    help="largest allowed drop of a mean quality (default 0.02)")
    rg.add_argument("--accept", action="store_true",
                    help="make the current summary the new baseline instead of checking")

    ss = sub.add_parser("sessions", help="a continuous session of one subject, with truth")
    ss.add_argument("datasets", type=Path, nargs="+", help="data set folders, one per action")
    ss.add_argument("out", type=Path, help="folder to write (frames.csv, truth.csv, "
                                           "repetitions.csv)")
    ss.add_argument("--subject", required=True)
    ss.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a SessionConfig setting (JSON value)")

    tp = sub.add_parser("templates", help="templates of a finished study, for live use")
    tp.add_argument("results", type=Path, help="the study's results folder (results/)")
    tp.add_argument("actions", nargs="+", help="actions (folders under results/)")
    tp.add_argument("out", type=Path, help="templates JSON to write")
    made = tp.add_mutually_exclusive_group()
    made.add_argument("--fold", type=int, default=0,
                      help="fold whose reference and CMA-ES weights to take (default 0)")
    made.add_argument("--all-subjects", action="store_true",
                      help="a reference and weights from every subject instead (runs CMA-ES)")
    tp.add_argument("--recursion", choices=["plain", "plw"], default=None,
                    help="the follower's recursion; its CMA-ES weights are the ones "
                         "optimised for it (plain: the study's weights-cma-plain.json; "
                         "default plain where the study has them, else plw, the paper's)")
    tp.add_argument("--mirror", nargs="*", default=[],
                    help="actions whose mirrored execution counts too (other leg or arm)")
    tp.add_argument("--iterations", type=int, default=300,
                    help="CMA-ES iterations (--all-subjects)")
    tp.add_argument("--turning", nargs=2, type=float, metavar=("LAG_S", "GAIN"),
                    help="the follower also compares each joint's turning (the study's "
                         "weights-cma-turning-plain.json; e.g. 0.1 4)")
    tp.add_argument("--assess", action="store_true",
                    help="also fit an assessor per action (correct / incorrect with "
                         "feedback) on the same subjects; needs results/<action>/incorrect")
    tp.add_argument("--choose-onset", action="store_true",
                    help="choose each template's onset_factor from --onset-grid on "
                         "continuous sessions of the same subjects, as the live study does "
                         "(about a minute); otherwise the monitor's default applies")
    tp.add_argument("--onset-grid", type=float, nargs="+", default=[0.4, 0.5, 0.6],
                    help="onset factors tried by --choose-onset (default 0.4 0.5 0.6)")
    tp.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE",
                    help="a MonitorConfig setting of the monitor the onset factors are "
                         "chosen for (e.g. detector=weighted)")

    tf = sub.add_parser("templates-from", help="templates from one's own annotated "
                        "executions (no study needed), for live use")
    tf.add_argument("executions", type=Path, nargs="+", help="folders of executions: what "
                    "'wooedtw ingest --annotations' wrote, or data set folders (one action "
                    "each)")
    tf.add_argument("out", type=Path, help="templates JSON to write")
    tf.add_argument("--recordings", nargs="+", default=[], help="only the executions cut "
                    "from these recordings (ids, as the ingest named them), e.g. one session "
                    "for templates, the others to test on")
    tf.add_argument("--use", default="first", help="which executions become templates: "
                    "first (of each execution type), first:K, all, or ids (comma "
                    "separated)")
    tf.add_argument("--weights", default="consistency",
                    choices=["consistency", "movement", "uniform", "variance", "cma"],
                    help="joint weights: how far each joint moves discounted by how "
                         "differently the other executions move it (consistency, the "
                         "default), how far it moves, uniform, the variance rule, or CMA-ES "
                         "on the other executions")
    tf.add_argument("--iterations", type=int, default=300, help="CMA-ES iterations "
                    "(--weights cma)")
    tf.add_argument("--mirror", nargs="*", default=[],
                    help="actions whose mirrored execution counts too (other leg or arm)")
    tf.add_argument("--classifier", action="store_true",
                    help="also fit an action classifier on the executions (two actions or "
                         "more); the monitor lets it rename only on evidence")
    tf.add_argument("--sessions", type=Path, nargs="*", default=[],
                    help="sessions with truth to choose each action's onset factor on (the "
                         "sessions/<recording> folders of an ingest)")
    tf.add_argument("--onset-grid", type=float, nargs="+", default=[0.3, 0.4, 0.5, 0.6],
                    help="onset factors tried with --sessions")
    tf.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a MonitorConfig setting saved with the "
                                              "templates")

    mo = sub.add_parser("monitor", help="follow a live stream: JSON lines per frame and event")
    mo.add_argument("templates", type=Path, help="templates JSON from 'wooedtw templates'")
    mo.add_argument("input", nargs="?", type=Path,
                    help="frames file (default: standard input), one frame per line")
    mo.add_argument("--strict", action="store_true",
                    help="stop with exit code 2 at a bad line instead of marking it missing")
    mo.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a MonitorConfig setting (JSON value) over "
                                              "the one saved in the templates file")
    mo.add_argument("--classifier", choices=["on", "evidence", "off"],
                    help="what the templates file's classifier may do: name the action "
                         "(the default), rename only with probability >= "
                         "classifier_confidence, or nothing")
    mo.add_argument("--end", choices=["own", "settled"],
                    help="where an event ends: at the repetition's own end (the default) "
                         "or where the end was decided")
    mo.add_argument("--format", choices=FORMATS, default=None,
                    help="the input is a recording of this format (replayed frame by "
                         "frame), not JSON lines")
    mo.add_argument("--count", action="store_true",
                    help="count repetitions done back to back (the repetition counter, "
                         "wooedtw.live.counter; --set takes its settings) instead of "
                         "finding them between rests")
    _reading_args(mo)

    lv = sub.add_parser("live", help="the live-sessions study on a finished study's results")
    lv.add_argument("results", type=Path)
    lv.add_argument("actions", nargs="+")
    lv.add_argument("--out", type=Path, required=True, help="folder for the tables")
    lv.add_argument("--mirror", nargs="*", default=[])
    lv.add_argument("--turning", nargs=2, type=float, metavar=("LAG_S", "GAIN"),
                    help="followers on pose and turning (weights-cma-turning-plain.json)")
    lv.add_argument("--recursion", choices=["plain", "plw"], default="plain",
                    help="the follower's recursion, with the CMA-ES weights optimised for "
                         "it (default plain: weights-cma-plain.json)")

    an = sub.add_parser("animate", help="GIF: a recording beside its reference under OE-DTW "
                                        "and WOOE-DTW, deviating joints in red")
    an.add_argument("results", type=Path, help="the study's results folder (results/)")
    an.add_argument("action", help="action (folder under results/)")
    an.add_argument("recording", help="recording id (correct or incorrect)")
    an.add_argument("out", type=Path, help="GIF to write")
    an.add_argument("--uiprmd", type=Path, default=None,
                    help="UI-PRMD folder (marker positions for the stick figures)")
    an.add_argument("--deviation", type=float, default=20.0,
                    help="degrees from the matched reference frame that turn a joint red")
    an.add_argument("--fps", type=float, default=20.0, help="frames per second of the GIF")
    an.add_argument("--view", default="auto", help="side, front, both, or auto: from the "
                    "plane the repetition moves in")
    an.add_argument("--caption", default="", help="a line under the panels (a verdict)")

    i = sub.add_parser("info", help="recordings, subjects, frames, segment shares of a data "
                       "set; or, with --moves, what moves in recordings of any format")
    i.add_argument("dataset", type=Path, help="a data set folder, or with --moves a source "
                   "of recordings (file, folder or manifest)")
    i.add_argument("--moves", action="store_true", help="the range of every marker axis, "
                   "angle component and raw triad axis, per side, largest first")
    i.add_argument("--format", choices=FORMATS, help="with --moves: the recordings' format "
                   "(default: ui-prmd with --movement, else from the files' endings)")
    _reading_args(i)
    i.add_argument("--top", type=int, default=15, help="with --moves: rows per kind")
    i.add_argument("--ranges", action="store_true", help="also per-joint motion ranges")
    i.add_argument("--segments", type=Path, metavar="PNG",
                   help="draw the segment signal of a sample of recordings with its segments "
                        "(and write the numbers to the same name with .csv)")
    i.add_argument("--sample", type=int, default=12, help="recordings drawn (--segments)")
    i.add_argument("--seed", type=int, default=1, help="seed of the sample (--segments)")
    return p


def _turning(args) -> tuple[float, float] | None:
    """--turning LAG_S GAIN, both positive finite numbers, or None."""
    if not args.turning:
        return None
    lag, gain = args.turning
    if not all(0 < x < float("inf") for x in (lag, gain)):
        raise ValueError(f"--turning: LAG_S and GAIN must be positive numbers, got {lag:g} "
                         f"{gain:g}")
    return float(lag), float(gain)


def _synth(args) -> int:
    from .data.files import writable_parent
    from .data.recording import save
    from .data.synth import SquatConfig, generate
    from .study.stages import _progress

    writable_parent(args.out, folder=True)  # before the work
    cfg = SquatConfig.from_dict(dict(args.settings), "--set")
    ds = generate(cfg, progress=_progress("synth"))
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _ingest(args) -> int:
    from .data.files import writable_parent
    from .data.readers import DatasetSpec
    from .data.recording import save
    from .data.segmenting import SegmentSignal
    from .data.skeleton import SQUAT_SEGMENTS
    from .study.stages import _progress, say

    writable_parent(args.out, folder=True)  # before the work
    if args.format == "physio-imu" and args.exercise is not None:
        return _ingest_physio(args)
    if args.found_templates:
        raise ValueError("--found-templates: only with --format physio-imu --exercise E")
    r, opts, own = _reading(args)
    if args.annotations is not None or args.format == "physio-imu":
        return _ingest_annotated(args, r, opts, own)
    segments = tuple(args.segments) if args.segments else SQUAT_SEGMENTS
    spec = DatasetSpec(args.action or getattr(own, "movement", "") or "action", segments,
                       SegmentSignal.from_dict(dict(args.signal), r.default_signal),
                       min_share=args.min_share)
    ds = r.dataset(args.source, spec, opts, own, progress=_progress("ingest"), report=say)
    if args.one_side:
        from .study.stages import one_side

        ds = one_side(ds, ds.action)
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _ingest_annotated(args, r, opts, own) -> int:
    """Whole recordings and an annotation table: executions and sessions."""

    from .data.annotations import AnnotationFormat
    from .data.continuous import read_annotated, write_annotated
    from .study.stages import _progress, say

    fmt = AnnotationFormat.from_dict({"first_frame": args.first_frame, "end": args.end,
                                      "columns": list(args.columns)}, "--annotations")
    signals = _signals(args.signals)
    datasets, sessions = read_annotated(args.format, args.source, args.annotations, opts,
                                        own.as_dict() if own is not None else None, fmt,
                                        signals, label=args.label,
                                        progress=_progress("read"), say=say)
    write_annotated(datasets, sessions, args.out)
    n = sum(len(d) for d in datasets.values())
    print(f"wrote {args.out}: {n} executions of {', '.join(datasets)} "
          f"({', '.join(f'{k} {len(d)}' for k, d in datasets.items())}) in "
          f"{len(sessions)} sessions")
    return 0


def _ingest_physio(args) -> int:
    """One exercise of the physio-imu layout: its executions, the templates of its
    template sessions and its test sessions (OUT/dataset, OUT/templates, OUT/sessions)."""
    from .data.imu import ImuRepresentation
    from .data.readers import physio_imu
    from .study.stages import say

    rep = ImuRepresentation.from_dict(dict(args.representation) | dict(args.option),
                                      "--representation")
    if not 0 <= args.found_templates <= 10:
        raise ValueError(f"--found-templates: a count of executions per type in 0-10, got "
                         f"{args.found_templates}")
    ds, tm, sessions = physio_imu.read_exercise(args.source, args.exercise, rep,
                                                progress=say, found=args.found_templates)
    physio_imu.write_exercise(ds, tm, sessions, args.out / "dataset",
                              args.out / "templates", args.out / "sessions")
    print(f"wrote {args.out}: {len(ds)} executions of {len(ds.subjects)} subjects, "
          f"{len(tm)} templates, {len(sessions)} sessions")
    return 0


def _signals(path: Path | None) -> dict:
    """Per label a `SegmentSignal`, from a YAML or JSON file (--signals)."""
    import yaml

    from .data.segmenting import SegmentSignal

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

    from .data.annotations import (
        AnnotationFormat,
        annotations_of,
        read_table,
        split_by_recording,
    )
    from .data.files import atomic_write_csv, writable_parent
    from .data.repetitions import RepetitionRule, split_segments
    from .study.stages import _progress, say

    writable_parent(args.out)
    signals = _signals(args.signals)
    rule = RepetitionRule.from_dict(dict(args.settings), "--set")
    fmt = AnnotationFormat.from_dict({"first_frame": args.first_frame, "end": args.end,
                                      "columns": list(args.columns)}, "--segments")
    r, opts, own = _reading(args)
    takes = r.takes(args.source, opts, own, _progress("read"))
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


def _folds(args) -> int:
    from .data.files import writable_parent
    from .study.stages import make_folds

    writable_parent(args.out)

    table = make_folds(args.dataset, args.out, args.folds, args.seed)
    print(f"wrote {args.out}: {table['fold'].value_counts().sort_index().tolist()} "
          "test recordings per fold")
    return 0


def _reference(args) -> int:
    from .data.files import writable_parent
    from .study.stages import choose_reference

    writable_parent(args.out)

    rid = choose_reference(args.dataset, args.folds, args.fold, args.out, args.choice)
    print(f"fold {args.fold}: reference {rid}")
    return 0


def _weights(args) -> int:
    from . import study
    from .data.files import writable_parent

    writable_parent(args.out)  # before the work (minutes of CMA-ES)

    if args.method == "variance":
        study.variance_weights(args.dataset, args.folds, args.fold, args.out)
    else:
        if args.reference is None:
            raise ValueError("--reference: required for --method cma")
        study.cma_weights(args.dataset, args.folds, args.fold, args.reference, args.out,
                          args.history, dict(args.settings))
    print(f"fold {args.fold}: {args.method} weights written to {args.out}")
    return 0


def _score(args) -> int:
    from .data.files import writable_parent
    from .study.stages import score

    writable_parent(args.out)

    table = score(args.dataset, args.folds, args.fold, args.reference, args.variance,
                  args.cma, args.out, args.fractions, args.diagonal_weight, args.methods)
    print(f"fold {args.fold}: {len(table)} scores written to {args.out}")
    return 0


def _aggregate(args) -> int:
    from .data.files import writable_parent
    from .study.stages import aggregate

    writable_parent(args.out)

    table = aggregate(args.scores, args.out)
    print(table.to_string(index=False, float_format="%.3f"))
    return 0


def _latency(args) -> int:
    from .data.files import writable_parent
    from .study.stages import latency

    writable_parent(args.out)

    table = latency(args.dataset, args.folds, args.fold, args.reference, args.out,
                    args.weights, args.repeats)
    print(table.to_string(index=False, float_format="%.2f"))
    return 0


def _compare(args) -> int:
    from .study.stages import compare_runs

    comparison, references = compare_runs(args.run_a, args.run_b, args.actions, args.labels,
                                          args.out)
    print(comparison.round(4).to_string(index=False))
    print(references.to_string(index=False))
    return 0


def _regress(args) -> int:
    from .study.regress import accept, check

    if args.accept:
        accept(args.current, args.baseline)
        print(f"accepted {args.current} as the new baseline {args.baseline}")
        return 0
    passed, report = check(args.current, args.baseline, args.tolerance)
    print(report)
    return 0 if passed else 1


def _animate(args) -> int:
    from .data.files import writable_parent
    from .study.animate import animate_recording

    writable_parent(args.out)
    out = animate_recording(args.results, args.action, args.recording, args.out, args.uiprmd,
                            args.caption, deviation_deg=args.deviation, fps=args.fps,
                            view=args.view)
    print(f"wrote {out}")
    return 0


def _info(args) -> int:
    from .data.info import joint_ranges, summary
    from .data.recording import load

    if args.movement or args.moves:
        from .data.readers import what_moves
        from .study.stages import _progress

        if args.top < 1:
            raise ValueError(f"--top: must be at least 1, got {args.top}")
        args.format = args.format or ("ui-prmd" if args.movement else _guess_format(
            args.dataset))
        r, opts, own = _reading(args)
        table = what_moves(args.format, args.dataset, opts,
                           own.as_dict() if own is not None else None, _progress("read"))
        what = args.movement or args.dataset
        for kind, part in table.groupby("kind", sort=False):
            print(f"{kind}s of {what} that move most (range per recording: its 90th "
                  f"percentile over recordings, and the median):")
            print(part.head(args.top).drop(columns="kind").to_string(
                index=False, float_format="%.1f"))
        return 0
    ds = load(args.dataset)
    for key, value in summary(ds).items():
        print(f"{key:<40} {value}")
    if args.ranges:
        print(joint_ranges(ds).to_string(index=False, float_format="%.1f"))
    if args.segments:
        from .study.plots import segment_signals

        if args.sample < 1:
            raise ValueError(f"--sample: must be at least 1, got {args.sample}")
        segment_signals(ds, args.segments, args.segments.with_suffix(".csv"), args.sample,
                        args.seed)
        print(f"wrote {args.segments} and {args.segments.with_suffix('.csv')}")
    return 0


def _guess_format(source: Path) -> str:
    """The format of a folder or file from its files' endings (--moves without
    --format)."""
    ends = {".c3d": "c3d", ".amc": "asf-amc", ".bvh": "bvh"}
    if source.is_file():
        found = {ends[source.suffix.lower()]} if source.suffix.lower() in ends else set()
    else:
        found = {ends[p.suffix.lower()] for p in source.rglob("*") if p.suffix.lower() in ends}
    if len(found) != 1:
        raise ValueError(f"{source}: say which format with --format ("
                         f"{'several found' if found else 'no .c3d, .amc or .bvh files'})")
    return found.pop()


def _sessions(args) -> int:
    from .data.files import atomic_write_csv, atomic_write_text, writable_parent
    from .data.recording import load
    from .data.sessions import SessionConfig, make_session

    writable_parent(args.out, folder=True)  # before the work, not after it
    datasets = {}
    for path in args.datasets:
        ds = load(path)
        datasets[ds.action if ds.action not in datasets else path.name] = ds
    cfg = SessionConfig.from_dict(dict(args.settings), "--set")
    sess = make_session(datasets, args.subject, cfg)
    args.out.mkdir(parents=True, exist_ok=True)
    flat = sess.stream().reshape(sess.n_frames, -1)  # unmeasured joints as nan
    atomic_write_text(args.out / "frames.csv",
                      "".join(",".join(f"{v:.7f}" for v in row) + "\n" for row in flat))
    atomic_write_csv(args.out / "truth.csv", sess.truth_table())
    atomic_write_csv(args.out / "repetitions.csv", sess.intervals())
    print(f"wrote {args.out}: {sess.n_frames} frames at {sess.frame_rate:g} Hz, "
          f"{len(sess.recordings)} repetitions of {', '.join(sess.actions)}")
    return 0


def _templates(args) -> int:
    from .data.files import writable_parent
    from .live.monitor import MonitorConfig
    from .live.templates import save_templates
    from .study.deploy import assessors_of_study, onset_factors_of_study, templates_of_study
    from .study.stages import say

    writable_parent(args.out)  # before the work (minutes with --all-subjects)
    fold = None if args.all_subjects else args.fold
    if args.recursion is None:  # plain where the study optimised weights for it
        from .study.layout import Results

        layout = Results(args.results)
        plain = fold is None or all(
            Path(layout.action_files(a, [fold], variants=("plain",)).weights["plain"][fold]
                 ).is_file() for a in args.actions)
        args.recursion = "plain" if plain else "plw"
        if not plain:
            say(f"templates: no plain-recursion weights of fold {fold} (a study without "
                "sessions): the follower uses the paper's (plw, weights-cma.json)")
    config = MonitorConfig.from_dict(dict(args.settings), "--set")
    templates, clf = templates_of_study(args.results, args.actions, fold, args.mirror,
                                        args.iterations, _turning(args), args.recursion)
    if args.choose_onset:
        templates, _ = onset_factors_of_study(
            args.results, templates, clf, fold, tuple(args.onset_grid), config=config,
            progress=say)
    assessors = assessors_of_study(args.results, templates, fold, say) if args.assess else []
    save_templates(templates, args.out, clf, assessors, config,
                   tuple(args.onset_grid) if args.choose_onset else None,
                   {"results": str(args.results), "fold": fold, "recursion": args.recursion})
    print(f"wrote {args.out}: {', '.join(t.action for t in templates)} "
          f"({'all subjects' if fold is None else f'fold {fold}'}"
          f"{', with assessors' if assessors else ''})")
    return 0


def _templates_from(args) -> int:
    from .data.files import writable_parent
    from .data.sessions import load_session
    from .live.classify import ActionClassifier
    from .live.monitor import MonitorConfig
    from .live.own import own_templates
    from .live.templates import save_templates
    from .study.deploy import execution_sets, onset_factors_on_sessions, own_weights_of
    from .study.stages import say

    writable_parent(args.out)
    if args.iterations < 1:
        raise ValueError(f"--iterations: must be at least 1, got {args.iterations}")
    config = MonitorConfig.from_dict(dict(args.settings), "--set")
    datasets = execution_sets(args.executions, args.recordings)
    use = args.use if args.use in ("first", "all") or args.use.startswith("first:") \
        else [u.strip() for u in args.use.split(",") if u.strip()]
    weights = own_weights_of(datasets, use, args.weights, args.iterations, say)
    templates = own_templates(datasets, use, weights, args.mirror, warn=say)
    clf = None
    if args.classifier:
        clf = ActionClassifier.fit({a: [r.rotations for r in ds]
                                    for a, ds in datasets.items()})
    grid = None
    if args.sessions:
        sessions = [load_session(p) for p in args.sessions]
        grid = tuple(args.onset_grid)
        if not all(0 < g < 10 for g in grid):
            raise ValueError(f"--onset-grid: factors must be in (0, 10), got {list(grid)}")
        templates = onset_factors_on_sessions(templates, sessions, grid, config, clf, say)
    else:
        say(f"templates-from: onset factors are the monitor's default {config.onset_factor:g}"
            " (no --sessions to choose them on)")
    save_templates(templates, args.out, clf, (), config, grid,
                   {"executions": [str(p) for p in args.executions], "use": args.use,
                    "weights": args.weights})
    print(f"wrote {args.out}: {len(templates)} templates ("
          f"{', '.join(f'{t.action} {t.reference_id}' for t in templates)})")
    return 0


def _monitor(args) -> int:
    from .live.stream import run_stream
    from .live.templates import TemplateSet

    settings = dict(args.settings)
    if args.count:
        from .live.counter import CounterConfig, CountingMonitor

        for key in ("classifier", "end"):
            if getattr(args, key):
                raise ValueError(f"--{key}: not a setting of the counter (--count)")
        mon = CountingMonitor(TemplateSet.load(args.templates).templates,
                              CounterConfig.from_dict(settings, "--set"))
    else:
        for key in ("classifier", "end"):
            if getattr(args, key):
                settings[key] = getattr(args, key)
        mon = TemplateSet.load(args.templates).monitor(settings, "--set")
    if args.format is not None:
        return _monitor_recording(args, mon)
    if args.input is None:  # bytes, so that a line that is not UTF-8 is one bad frame
        run_stream(mon, sys.stdin.buffer, strict=args.strict, source="<stdin>")
        return 0
    if args.input.is_dir():
        raise ValueError(f"{args.input}: is a folder, expected a frames file")
    try:
        fh = args.input.open("rb")
    except FileNotFoundError:
        raise ValueError(f"{args.input}: missing") from None
    with fh:
        run_stream(mon, fh, strict=args.strict, source=str(args.input))
    return 0


def _monitor_recording(args, mon) -> int:
    """A recording of any format through the monitor, as a stream would send it."""
    from .live.stream import replay

    if args.input is None:
        raise ValueError("--format: name the recording to replay (input)")
    r, opts, own = _reading(args)
    takes = r.takes(args.input, opts, own)
    for take in takes:
        if take.joint_names != mon.joint_names:
            raise ValueError(f"{take.source}: its channels {list(take.joint_names)[:3]}... "
                             f"are not the templates' {list(mon.joint_names)[:3]}...")
        replay(mon, take.frames, take.id if len(takes) > 1 else "")
    return 0


def _live(args) -> int:
    from .study.layout import Results
    from .study.live_sessions import run_files
    from .study.stages import say

    layout = Results(args.results)
    turning = _turning(args)
    variants = {args.recursion} | ({"turning-plain"} if turning else set())
    files = {a: layout.action_files(a, variants=sorted(variants)) for a in args.actions}
    tables = run_files(files, args.out, args.mirror, progress=say,
                       turning=turning, recursion=args.recursion)
    print(tables["summary"].T.to_string(header=False))
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    commands = {"synth": _synth, "ingest": _ingest, "folds": _folds, "info": _info,
                "reference": _reference, "weights": _weights, "score": _score,
                "aggregate": _aggregate, "latency": _latency, "regress": _regress,
                "compare": _compare,
                "sessions": _sessions, "templates": _templates, "monitor": _monitor,
                "templates-from": _templates_from,
                "animate": _animate, "repetitions": _repetitions,
                "live": _live}
    try:
        if args.command == "bench":
            from .bench import main as bench

            return bench(quick=args.quick)
        return commands[args.command](args)
    except ValueError as exc:  # bad input: one line, exit code 2, no traceback
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader of a pipe went away: not an error of ours
        _quiet_stdout()
        return 0
    except OSError as exc:  # a path the system refused (permissions, a full disk, ...)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001  (the promise: never a traceback)
        if os.environ.get(TRACEBACK):
            raise
        what = " ".join(str(exc).split())[:200]
        print(f"error: internal error in 'wooedtw {args.command}' ({type(exc).__name__}: "
              f"{what}); this is a bug, please report it with the traceback that "
              f"{TRACEBACK}=1 wooedtw ... shows", file=sys.stderr)
        return 1


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that Python's flush at exit into the closed pipe
    does not print a second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
