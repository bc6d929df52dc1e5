"""Commands that run the live monitor: ``monitor`` (a stream or a recording), ``live``
(the live-sessions study) and ``animate`` (a recording beside its reference)."""

from __future__ import annotations

import sys
from pathlib import Path

from .._messages import say
from ._common import FORMATS, _kv, _reading, _reading_args, _refuse_reading, _turning


def add_parsers(sub) -> None:
    """monitor, live, animate."""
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


def _monitor(args) -> int:
    from ..live.stream import run_stream
    from ..live.templates import TemplateSet

    if args.format is None:
        _refuse_reading(args, "only with --format (a recording to read with it; a stream's "
                              "lines are the templates' channels as they are)")
    settings = dict(args.settings)
    if args.count:
        from ..live.counter import CounterConfig, CountingMonitor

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
    from ..data.channels import channels_differ
    from ..live.stream import replay

    if args.input is None:
        raise ValueError("--format: name the recording to replay (input)")
    r, opts, own = _reading(args)
    takes = r.takes(args.input, opts, own)
    for take in takes:
        if take.joint_names != mon.joint_names:
            raise ValueError(f"{take.source}: its channels {list(take.joint_names)[:3]}... "
                             f"are not the templates' {list(mon.joint_names)[:3]}...")
        why = channels_differ(take.channels, mon.channels) if take.channels else None
        if why is not None:  # same names, read otherwise (--option dims=3 for 2-D ones)
            raise ValueError(f"{take.source}: {why}: not read as the templates' recordings "
                             "were (--option, --representation)")
    for take in takes:
        replay(mon, take.frames, take.id if len(takes) > 1 else "")
    return 0


def _live(args) -> int:
    from ..study.layout import Results
    from ..study.live_sessions import run_files

    layout = Results(args.results)
    turning = _turning(args)
    variants = {args.recursion} | ({"turning-plain"} if turning else set())
    files = {a: layout.action_files(a, variants=sorted(variants)) for a in args.actions}
    tables = run_files(files, args.out, args.mirror, progress=say,
                       turning=turning, recursion=args.recursion)
    print(tables["summary"].T.to_string(header=False))
    return 0


def _animate(args) -> int:
    from ..data.files import writable_parent
    from ..study.animate import animate_recording

    writable_parent(args.out)
    out = animate_recording(args.results, args.action, args.recording, args.out, args.uiprmd,
                            args.caption, deviation_deg=args.deviation, fps=args.fps,
                            view=args.view)
    print(f"wrote {out}")
    return 0
