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


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wooedtw", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="time the online aligner and batch evaluator vs peers")
    b.add_argument("--quick", action="store_true", help="small sizes (smoke test)")

    s = sub.add_parser("synth", help="generate the synthetic squat data set")
    s.add_argument("out", type=Path, help="data set folder to write")
    s.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE", help="a SquatConfig setting (JSON value)")

    g = sub.add_parser("ingest", help="read real recordings into a data set")
    g.add_argument("--format", required=True,
                   choices=["ui-prmd", "c3d", "asf-amc", "bvh", "table", "physio-imu",
                            "imu-table"])
    g.add_argument("source", type=Path, help="UI-PRMD folder, C3D folder, ASF/AMC folder, "
                   "BVH folder, table file, physio-imu folder or IMU table (CSV, Parquet)")
    g.add_argument("out", type=Path, help="data set folder to write")
    g.add_argument("--movement", default="m01", help="UI-PRMD movement (m01 ... m10)")
    g.add_argument("--joints", nargs="+", help="joints to keep, by name, in this order")
    g.add_argument("--action", help="motor action name (bvh, table)")
    g.add_argument("--segments", nargs="+", help="ordered segment names (bvh, table)")
    g.add_argument("--frame-rate", type=float, help="frames per second (ui-prmd, table)")
    g.add_argument("--max-gap", type=int, default=30, help="longest gap filled (frames)")
    g.add_argument("--signal", type=_kv, action="append", default=[], metavar="KEY=VALUE",
                   help="segment signal setting (ui-prmd, c3d), e.g. markers='[\"RANK\"]', "
                        "side=either, preset=pelvis; default: the pelvis preset")
    g.add_argument("--vectors", nargs="+", default=[],
                   help="c3d: markers to align on as vector channels (relative to --origin)")
    g.add_argument("--origin", nargs="+", default=[],
                   help="c3d: markers whose mean each --vectors marker is taken from")
    g.add_argument("--one-side", action="store_true",
                   help="mirror the recordings of the less common leading side (a movement "
                        "done with either limb); each recording's side goes in the manifest")
    g.add_argument("--min-share", type=float, default=1.0,
                   help="share of recordings that must be segmented (ui-prmd; default 1)")
    g.add_argument("--sensor", choices=["vicon", "kinect"], default="vicon",
                   help="ui-prmd: the Vicon or the Kinect recordings")
    g.add_argument("--exercise", type=int, default=1, help="physio-imu: the exercise (1-8)")
    g.add_argument("--annotations", type=Path,
                   help="imu-table: the annotation table (start, end exclusive, label, type)")
    g.add_argument("--subject", default="s1", help="imu-table: the subject's name")
    g.add_argument("--representation", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="physio-imu, imu-table: an ImuRepresentation setting, e.g. "
                        "'channels=[\"acc\",\"gyr\",\"mag\"]'")
    g.add_argument("--correctness", choices=["correct", "incorrect", "both"],
                   default="correct",
                   help="ui-prmd: its correct executions, its incorrect ones, or both")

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
    tp.add_argument("--recursion", choices=["plain", "plw"], default="plain",
                    help="the follower's recursion; its CMA-ES weights are the ones "
                         "optimised for it (plain: the study's weights-cma-plain.json)")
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

    mo = sub.add_parser("monitor", help="follow a live stream: JSON lines per frame and event")
    mo.add_argument("templates", type=Path, help="templates JSON from 'wooedtw templates'")
    mo.add_argument("input", nargs="?", type=Path,
                    help="frames file (default: standard input), one frame per line")
    mo.add_argument("--strict", action="store_true",
                    help="stop with exit code 2 at a bad line instead of marking it missing")
    mo.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a MonitorConfig setting (JSON value) over "
                                              "the one saved in the templates file")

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

    i = sub.add_parser("info", help="recordings, subjects, frames, segment shares; or, for "
                       "a UI-PRMD folder and --movement, what moves")
    i.add_argument("dataset", type=Path, help="a data set folder, or a UI-PRMD folder with "
                   "--movement")
    i.add_argument("--moves", action="store_true", help="for a folder of C3D files or "
                   "(with --movement) UI-PRMD's: the range of every marker axis and angle "
                   "component, per side, largest first")
    i.add_argument("--movement", default=None, help="with a UI-PRMD folder: list what moves "
                   "in this movement (implies --moves)")
    i.add_argument("--sensor", default="vicon", help="with --movement: vicon or kinect")
    i.add_argument("--top", type=int, default=15, help="with --movement: rows per kind")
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
    from .data.recording import save
    from .data.synth import SquatConfig, generate
    from .study.stages import _progress

    cfg = SquatConfig.from_dict(dict(args.settings), "--set")
    ds = generate(cfg, progress=_progress("synth"))
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _ingest(args) -> int:
    from .data import ingest
    from .data.recording import save
    from .data.skeleton import SQUAT_SEGMENTS
    from .study.stages import _progress, say

    segments = tuple(args.segments) if args.segments else SQUAT_SEGMENTS
    if args.format == "ui-prmd":
        kw = dict(movement=args.movement, max_gap=args.max_gap, segment_names=segments,
                  signal=ingest.SegmentSignal.from_dict(dict(args.signal)),
                  min_share=args.min_share, correctness=args.correctness,
                  sensor=args.sensor)
        if args.joints:
            kw["joints"] = tuple(args.joints)
        if args.frame_rate:
            kw["frame_rate"] = args.frame_rate
        ds = ingest.read_uiprmd(args.source, ingest.UIPRMDOptions(**kw),
                                progress=_progress("ingest"), report=say)
    elif args.format in ("physio-imu", "imu-table"):
        return _ingest_imu(args)
    elif args.format == "c3d":
        from .data.c3d_files import read_c3d_folder

        ds = read_c3d_folder(args.source, args.action or "action", segments,
                             ingest.SegmentSignal.from_dict(dict(args.signal)),
                             joints=args.joints or (), vectors=args.vectors,
                             origin=args.origin, max_gap=args.max_gap,
                             min_share=args.min_share, progress=_progress("ingest"),
                             report=say)
    elif args.format == "asf-amc":
        from .data.acclaim import read_acclaim_folder

        ds = read_acclaim_folder(args.source, args.action or "action", segments,
                                 ingest.SegmentSignal.from_dict(dict(args.signal)),
                                 joints=args.joints or (),
                                 frame_rate=args.frame_rate or 120.0,
                                 min_share=args.min_share, progress=_progress("ingest"),
                                 report=say)
    elif args.format == "bvh":
        ds = ingest.read_bvh_folder(args.source, args.action or "action", segments,
                                    joints=args.joints)
    else:
        if not args.frame_rate:
            raise ValueError("--frame-rate: required for --format table")
        ds = ingest.read_table(args.source, args.action or "action", segments,
                               args.frame_rate, args.max_gap)
    if args.one_side:
        from .study.stages import one_side

        ds = one_side(ds, ds.action)
    save(ds, args.out)
    print(f"wrote {args.out}: {len(ds)} recordings of {len(ds.subjects)} subjects")
    return 0


def _ingest_imu(args) -> int:
    """Annotated continuous inertial recordings: executions, templates (physio-imu) and
    sessions with truth, into OUT/dataset, OUT/templates, OUT/sessions (OUT/session)."""
    from .data import physio_imu
    from .data.imu import ImuRepresentation, read_annotations, read_imu_table
    from .data.recording import save
    from .data.sessions import save_session
    from .study.stages import say

    rep = ImuRepresentation.from_dict(dict(args.representation), "--representation")
    if args.format == "physio-imu":
        ds, tm, sessions = physio_imu.read_exercise(args.source, args.exercise, rep,
                                                    progress=say)
        physio_imu.write_exercise(ds, tm, sessions, args.out / "dataset",
                                  args.out / "templates", args.out / "sessions")
        print(f"wrote {args.out}: {len(ds)} executions of {len(ds.subjects)} subjects, "
              f"{len(tm)} templates, {len(sessions)} sessions")
        return 0
    if args.annotations is None:
        raise ValueError("--annotations: required for --format imu-table")
    raw = read_imu_table(args.source, args.frame_rate)
    notes = read_annotations(args.annotations, raw.n_frames, args.action)
    ds, session = physio_imu.annotated_imu(raw, notes, rep, args.subject)
    save(ds, args.out / "dataset")
    save_session(session, args.out / "session")
    how = [r.source.rsplit(" ", 1)[-1] for r in ds]
    print(f"wrote {args.out}: {len(ds)} executions ({how.count('signal')} segmented by the "
          f"signal, {how.count('alignment')} by alignment, {how.count('even')} evenly) and "
          f"the session ({session.n_frames} frames)")
    return 0


def _folds(args) -> int:
    from .study.stages import make_folds

    table = make_folds(args.dataset, args.out, args.folds, args.seed)
    print(f"wrote {args.out}: {table['fold'].value_counts().sort_index().tolist()} "
          "test recordings per fold")
    return 0


def _reference(args) -> int:
    from .study.stages import choose_reference

    rid = choose_reference(args.dataset, args.folds, args.fold, args.out, args.choice)
    print(f"fold {args.fold}: reference {rid}")
    return 0


def _weights(args) -> int:
    from . import study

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
    from .study.stages import score

    table = score(args.dataset, args.folds, args.fold, args.reference, args.variance,
                  args.cma, args.out, args.fractions, args.diagonal_weight, args.methods)
    print(f"fold {args.fold}: {len(table)} scores written to {args.out}")
    return 0


def _aggregate(args) -> int:
    from .study.stages import aggregate

    table = aggregate(args.scores, args.out)
    print(table.to_string(index=False, float_format="%.3f"))
    return 0


def _latency(args) -> int:
    from .study.stages import latency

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
        from .data.c3d_files import what_moves as c3d_moves
        from .data.ingest import what_moves
        from .study.stages import _progress

        if args.top < 1:
            raise ValueError(f"--top: must be at least 1, got {args.top}")
        if args.movement:
            table, what = what_moves(args.dataset, args.movement, args.sensor,
                                     progress=_progress("read")), args.movement
        else:
            table, what = c3d_moves(args.dataset, progress=_progress("read")), args.dataset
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


def _monitor(args) -> int:
    from .live.stream import run_stream
    from .live.templates import TemplateSet

    mon = TemplateSet.load(args.templates).monitor(dict(args.settings), "--set")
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
                "animate": _animate,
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
