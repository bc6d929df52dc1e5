"""Command line: ``wooedtw <command>``."""

from __future__ import annotations

import argparse
import sys


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wooedtw", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bench", help="time the online aligner and batch evaluator vs peers")
    b.add_argument("--quick", action="store_true", help="small sizes (smoke test)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "bench":
            from .bench import main as bench

            return bench(quick=args.quick)
    except ValueError as exc:  # bad input: one line, exit code 2, no traceback
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":
    sys.exit(main())
