"""The fenced code blocks of docs/*.md and how each shell block is tested
(`tests/test_docs.py`; `python tests/docs_blocks.py` prints the count per page).

A shell block is fenced as ```` ```bash ```` (commands) or ```` ```console ```` (``$ ``
commands, each followed by what it prints, which the test checks); every other block
names its language (``text``, ``python``, ``yaml``, ...). A shell block runs for real,
unless the line right before its fence says otherwise, with the reason the sentence
before it gives the reader:

- ``<!-- docs-test: dry-run (reason) -->``: its ``snakemake`` lines run as dry runs
  (``snakemake -n``): full studies of many minutes;
- ``<!-- docs-test: slow (reason) -->``: run for real in the slow tests;
- ``<!-- docs-test: skip (reason) -->``: not run (a camera, a capture program).
"""

from __future__ import annotations

import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SHELL = ("bash", "console")
MODES = ("run", "slow", "dry-run", "skip")
FENCE = re.compile(r"^([ \t]*)```([\w-]*)[^\n]*\n(.*?)^\1```[ \t]*$", re.M | re.S)
MARK = re.compile(r"<!--\s*docs-test:\s*([\w-]+)\s*(?:\((.*?)\))?\s*-->")


@dataclass(frozen=True)
class Block:
    """One fenced block of a page."""

    page: str
    line: int
    lang: str
    text: str
    mode: str = "run"
    reason: str = ""

    @property
    def where(self) -> str:
        return f"docs/{self.page}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """Every fenced block of `page`, in order, with its test mode."""
    text = page.read_text()
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mark = MARK.search(before)
        mode, reason = (mark.group(1), (mark.group(2) or "").strip()) if mark else ("run", "")
        body = textwrap.dedent(m.group(3)) if m.group(1) else m.group(3)
        out.append(Block(page.name, line, m.group(2), body, mode, reason))
    return out


def every_block() -> list[Block]:
    return [b for page in sorted(DOCS.glob("*.md")) for b in blocks(page)]


def commands(text: str) -> list[str]:
    """The commands of a bash block, continuation lines joined."""
    return [c for c in re.sub(r"\\\n", " ", text).splitlines() if c.strip()
            and not c.lstrip().startswith("#")]


def console(text: str) -> list[tuple[str, str]]:
    """A console block's (command, what the page says it prints) pairs."""
    pairs: list[tuple[str, list[str]]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("$ "):
            cmd = line[2:]
            while cmd.endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd = cmd[:-1] + " " + lines[i].strip()
            pairs.append((cmd, []))
        elif pairs:
            pairs[-1][1].append(line)
        i += 1
    return [(c, "\n".join(out)) for c, out in pairs]


def dry(command: str) -> str:
    """A snakemake command as a dry run (``-n`` after the program's name)."""
    return re.sub(r"^(\s*\S*snakemake)(?=\s|$)", r"\1 -n", command)


def figure() -> dict[str, int]:
    """Shell blocks of docs/ by how they are tested."""
    counts = dict.fromkeys(MODES, 0)
    for b in every_block():
        if b.lang in SHELL:
            counts[b.mode] += 1
    return counts


if __name__ == "__main__":
    pages: dict[str, dict[str, int]] = {}
    for b in every_block():
        if b.lang in SHELL:
            pages.setdefault(b.page, dict.fromkeys(MODES, 0))[b.mode] += 1
    for page, counts in pages.items():
        print(f"{page:28s}", "  ".join(f"{m} {n}" for m, n in counts.items()))
    total = figure()
    print(f"{'all':28s}", "  ".join(f"{m} {n}" for m, n in total.items()),
          f"  of {sum(total.values())}")
    for b in every_block():
        if b.mode in ("skip", "dry-run"):
            print(f"{b.where}: {b.mode} ({b.reason})")
    sys.exit(0)
