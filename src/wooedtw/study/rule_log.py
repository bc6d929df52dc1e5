"""A workflow rule's log: stderr routed to it while a stage runs, and what goes wrong said
in one line (`log_to`).
"""

from __future__ import annotations

import sys
from pathlib import Path

from .._messages import console_progress


class log_to:
    """Route stderr (progress lines, warnings) to a rule's log file while a stage runs;
    progress lines (`say_progress`) reach the console too, now and then, after the job's
    name (the rule and its log file's name).

    A stage stopped by bad input (ValueError, or a path the system refused) ends the
    script with its one-line reason in the log and on the console and exit code 2, not a
    traceback: Snakemake then reports the failed rule and its log. Anything else is a bug
    of ours: one line on the console naming the rule and where it broke, and the whole
    traceback in the log (exit code 1).
    """

    def __init__(self, path, rule: str = ""):
        self.path = Path(path)
        self.rule = rule or self.path.parent.name

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open("w")
        self._old = sys.stderr
        sys.stderr = self._file
        job = self.path.stem if self.rule.startswith(self.path.parent.name) else \
            f"{self.path.parent.name}/{self.path.stem}"
        console_progress(self._old, f"{self.rule} {job}")
        return self

    def __exit__(self, kind, exc, tb):
        console_progress(None)
        if kind is None or issubclass(kind, SystemExit):
            sys.stderr = self._old
            self._file.close()
            return False
        bad_input = issubclass(kind, ValueError | OSError)
        if bad_input:
            line = f"error: {one_line(exc)}"
        elif issubclass(kind, KeyboardInterrupt):
            line = "interrupted"
        else:
            import traceback

            traceback.print_exception(kind, exc, tb, file=self._file)
            frame = traceback.extract_tb(tb)[-1]
            what = " ".join(str(exc).split())[:160]
            line = (f"error: internal error in rule {self.rule} ({kind.__name__}: {what}) at "
                    f"{Path(frame.filename).name}:{frame.lineno}; this is a bug, the "
                    f"traceback is in {self.path}")
        print(line, file=self._file, flush=True)
        print(line, file=self._old, flush=True)
        sys.stderr = self._old
        self._file.close()
        raise SystemExit(2 if bad_input else 130 if issubclass(kind, KeyboardInterrupt)
                         else 1) from None


def one_line(exc: BaseException) -> str:
    """A ValueError's message, or an OSError's with the file it names (a full disk, a
    folder that may not be written), on one line."""
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror or exc}"
    return " ".join(str(exc).split("\n"))
