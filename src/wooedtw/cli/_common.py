"""What every group of commands shares: the reading options, key=value settings, --turning,
and the one-line handling of whatever goes wrong in a command."""

from __future__ import annotations

import argparse
import json
import os
import sys

#: the environment variable that shows the traceback of an internal error
TRACEBACK = "WOOEDTW_TRACEBACK"


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """A command's help: each option's default where it has one to say (not for a flag,
    an empty list or no value) and not said in its help already, and the epilog's
    example as written."""

    def _get_help_string(self, action) -> str:
        text = action.help or ""
        default = action.default
        if (not action.option_strings or "default" in text or default is None
                or default is False or default is argparse.SUPPRESS
                or (isinstance(default, str | list | tuple) and not default)):
            return text
        shown = " ".join(map(str, default)) if isinstance(default, list | tuple) else default
        return f"{text} (default: {str(shown).replace('%', '%%')})".lstrip()


def command(sub, name: str, summary: str, example: str) -> argparse.ArgumentParser:
    """A sub-command's parser: `summary` in the list of commands and atop its help,
    `example` (one command line) below its options."""
    return sub.add_parser(name, help=summary, description=summary,
                          epilog=f"example:\n  {example}", formatter_class=HelpFormatter)


def _kv(text: str) -> tuple[str, object]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    key, value = text.split("=", 1)
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


#: the formats of `wooedtw.data.readers.READERS` (named here so that `--help` loads none
#: of them; tests/test_own_recordings.py keeps the two lists equal)
FORMATS = ("ui-prmd", "c3d", "asf-amc", "bvh", "table", "imu-table", "physio-imu", "landmarks")


def _reading_args(sp) -> None:
    """The reading options every format takes the same way, and its own."""
    first = len(sp._actions)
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
    # each option's flag and default, so that a command that reads no files can refuse them
    sp.set_defaults(reading_flags=tuple((a.dest, a.option_strings[0], a.default)
                                        for a in sp._actions[first:]))


def _refuse_reading(args, why: str) -> None:
    """ValueError naming the first reading option given (one of `_reading_args`, set to
    other than its default) to a command that reads no files with it (`why`)."""
    for dest, flag, default in args.reading_flags:
        if getattr(args, dest) != default:
            raise ValueError(f"{flag}: {why}")


#: the formats that read --representation
IMU_FORMATS = ("imu-table", "physio-imu")


def _read_options(args, unread=None, why: str = ""):
    """The `ReadOptions` of the reading args, checked where they enter: a bad value, or
    one set that is in `unread` (what `why` never reads), named as the command-line
    option the user wrote."""
    from ..data.readers import ReadOptions

    try:
        opts = ReadOptions.from_dict({"frame_rate": args.frame_rate, "units": args.units,
                                      "subject": args.subject,
                                      "subject_pattern": args.subject_pattern,
                                      "joints": list(args.joints),
                                      "max_gap": args.max_gap}, "option")
        if unread is not None:
            opts.refuse_unread(unread, why)
    except ValueError as exc:  # name the command-line option, as the user wrote it
        key, _, why = str(exc).partition(": ")
        raise ValueError(f"--{key.split('.', 1)[-1].replace('_', '-')}: {why}") from None
    return opts


def _reading(args):
    """The reader, common options and own options of --format and the reading args."""
    from ..data.readers import reader

    r = reader(args.format)
    opts = _read_options(args, r.unread, f"format {r.name}")
    if args.representation and args.format not in IMU_FORMATS:
        raise ValueError(f"--representation: only with --format {' or '.join(IMU_FORMATS)} "
                         f"(format {args.format} reads no IMU)")
    own = dict(args.option) | dict(args.representation)
    for key in ("movement", "sensor", "correctness"):
        if getattr(args, key, None):
            own[key] = getattr(args, key)
    for key in ("vectors", "origin"):
        if getattr(args, key, None):
            own[key] = list(getattr(args, key))
    return r, opts, r.own_options(own, "--option")


def _turning(args) -> tuple[float, float] | None:
    """--turning LAG_S GAIN, both positive finite numbers, or None."""
    if not args.turning:
        return None
    lag, gain = args.turning
    if not all(0 < x < float("inf") for x in (lag, gain)):
        raise ValueError(f"--turning: LAG_S and GAIN must be positive numbers, got {lag:g} "
                         f"{gain:g}")
    return float(lag), float(gain)


def run(command, args) -> int:
    """`command(args)`'s exit code; bad input, a closed pipe, a refused path, Ctrl-C and
    a bug of ours each end in one line on stderr and their own exit code."""
    stdout, sys.stdout = sys.stdout, _NamedStdout(sys.stdout)
    try:
        code = command(args)
        sys.stdout.flush()  # here, not at exit: a full disk behind '>' is one line too
        return code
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
    finally:
        sys.stdout = stdout


class _NamedStdout:
    """Standard output whose write errors name it (``<stdout>``: a full disk or a device
    behind a redirection), so that the one line says where; all else as the stream."""

    def __init__(self, stream):
        self._stream = stream

    def _named(self, call, *a):
        try:
            return call(*a)
        except BrokenPipeError:  # the reader went away: `run` ends quietly
            raise
        except OSError as exc:
            if exc.filename is not None or exc.errno is None:
                raise
            raise OSError(exc.errno, exc.strerror, "<stdout>") from None

    def write(self, text: str) -> int:
        return self._named(self._stream.write, text)

    def flush(self) -> None:
        self._named(self._stream.flush)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that Python's flush at exit into the closed pipe
    does not print a second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
