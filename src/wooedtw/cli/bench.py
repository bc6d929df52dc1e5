"""``wooedtw bench``: the aligners' speed against their peers."""

from __future__ import annotations

from ._common import command


def add_parsers(sub) -> None:
    """bench."""
    b = command(sub, "bench", "time the online aligner and batch evaluator vs peers",
                "wooedtw bench --quick")
    b.add_argument("--quick", action="store_true", help="small sizes (smoke test)")


def _bench(args) -> int:
    from ..bench import main

    return main(quick=args.quick)
