"""Messages and progress for the person at the console, on stderr (stdout stays for
what a command prints as its result): below every layer, so that the library's long
steps, the study's stages and the command line all report the same way.

Inside a workflow rule, stderr is the rule's log (`wooedtw.study.log_to`); the lines of
a long step's progress (`say_progress`, `progress`) then reach the console too, a short
line now and then, so that a run of many minutes shows that it is working and where.
"""

from __future__ import annotations

import sys
import time

#: the fewest seconds between two of a rule's progress lines on the console (all of them
#: go to its log)
CONSOLE_SECONDS = 15.0


class _Console:
    """The console while a rule's log takes stderr: its stream, the job's name and when
    its last progress line went there."""

    stream = None
    label = ""
    last = float("-inf")


_CONSOLE = _Console()


def say(msg: str) -> None:
    """One line on stderr, at once."""
    print(msg, file=sys.stderr, flush=True)


def say_progress(msg: str) -> None:
    """A line of a long step's progress: as `say`, and while a rule's log takes stderr
    (`console_progress`) also on the console, after the job's name, at most one line
    every `CONSOLE_SECONDS`."""
    say(msg)
    c = _CONSOLE
    if c.stream is None or c.stream is sys.stderr:
        return
    now = time.monotonic()
    if now - c.last >= CONSOLE_SECONDS:
        c.last = now
        print(f"{c.label}: {msg}" if c.label else msg, file=c.stream, flush=True)


def console_progress(stream, label: str = "") -> None:
    """Send progress lines also to `stream` (the console a rule's log has taken stderr
    from), after `label` (the job's name); None: no more."""
    _CONSOLE.stream, _CONSOLE.label, _CONSOLE.last = stream, label, float("-inf")


def progress(label: str):
    """A callback ``show(done, total)`` that says ``label: done/total`` every tenth step
    and at the last (nothing for a single step), as a progress line (`say_progress`)."""
    def show(done: int, total: int) -> None:
        if total > 1 and (done == total or done % 10 == 0):  # one file: no counter
            say_progress(f"{label}: {done}/{total}")
    return show
