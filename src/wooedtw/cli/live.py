"""The command that runs the live monitor: ``monitor`` (a stream or a recording)."""

from __future__ import annotations

import sys
from pathlib import Path

from ._common import FORMATS, _kv, _reading, _reading_args, _refuse_reading, command


def add_parsers(sub) -> None:
    """monitor."""
    mo = command(sub, "monitor", "follow a live stream: JSON lines per frame and event",
                 "wooedtw monitor templates.json frames.csv --strict")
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


def _monitor(args) -> int:
    from ..live.stream import run_stream
    from ..live.templates_file import TemplateSet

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
