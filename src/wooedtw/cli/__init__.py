"""Command line: ``wooedtw <command>``.

Bad input: one line on stderr, exit code 2. Ctrl-C: one line, exit code 130. Anything
else that goes wrong is a bug of ours: one line saying so, exit code 1, and with
``WOOEDTW_TRACEBACK=1`` in the environment the traceback.
"""

from __future__ import annotations

import argparse
import sys

from . import bench, data, info, live, results, study, templates
from ._common import FORMATS, TRACEBACK, run
from .bench import _bench
from .data import _ingest, _repetitions, _synth, _synth_imu
from .info import _info
from .live import _monitor
from .results import _animate, _live, _templates
from .study import (
    _aggregate,
    _compare,
    _folds,
    _latency,
    _reference,
    _regress,
    _score,
    _verify,
    _weights,
)
from .templates import _sessions, _templates_from

__all__ = ["FORMATS", "TRACEBACK", "main"]

#: the groups of commands, in the order `wooedtw --help` lists them
GROUPS = (bench, data, study, results, templates, live, info)


#: the top help: what `__doc__` says, in plain words (no markup)
DESCRIPTION = """The wooedtw commands: data sets, the study's stages, templates and the live
monitor. Bad input: one line on stderr, exit code 2. Ctrl-C: one line, exit code 130.
Anything else that goes wrong is a bug of ours: one line saying so, exit code 1, and with
WOOEDTW_TRACEBACK=1 in the environment the traceback."""
EPILOG = """example:
  wooedtw synth data/squat && wooedtw info data/squat

'wooedtw COMMAND --help' shows a command's options, their defaults and an example."""


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose refusal of a command line is one line like every other
    bad input's (argparse's own prints the usage block before it)."""

    def error(self, message: str):
        message = " ".join(message.removeprefix("argument ").split())
        self.exit(2, f"error: {message} ('{self.prog} --help' shows the usage)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="wooedtw", description=DESCRIPTION, epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    for group in GROUPS:
        group.add_parsers(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    # looked up here, by this module's names, so that a test can stand in for a command
    commands = {"bench": _bench, "synth": _synth, "ingest": _ingest, "folds": _folds,
                "info": _info, "reference": _reference, "weights": _weights, "score": _score,
                "aggregate": _aggregate, "latency": _latency, "regress": _regress,
                "compare": _compare, "verify": _verify,
                "sessions": _sessions, "templates": _templates, "monitor": _monitor,
                "templates-from": _templates_from,
                "animate": _animate, "repetitions": _repetitions, "synth-imu": _synth_imu,
                "live": _live}
    return run(commands[args.command], args)


if __name__ == "__main__":
    sys.exit(main())
