"""Messages and progress for the person at the console, on stderr (stdout stays for
what a command prints as its result): below every layer, so that the library's long
steps, the study's stages and the command line all report the same way."""

from __future__ import annotations

import sys


def say(msg: str) -> None:
    """One line on stderr, at once."""
    print(msg, file=sys.stderr, flush=True)


def progress(label: str):
    """A callback ``show(done, total)`` that says ``label: done/total`` every tenth step
    and at the last (nothing for a single step)."""
    def show(done: int, total: int) -> None:
        if total > 1 and (done == total or done % 10 == 0):  # one file: no counter
            say(f"{label}: {done}/{total}")
    return show
