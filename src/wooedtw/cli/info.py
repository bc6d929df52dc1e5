"""``wooedtw info``: what a data set holds, or what moves in recordings of any format."""

from __future__ import annotations

from pathlib import Path

from .._messages import progress
from ._common import FORMATS, _reading, _reading_args, command


def add_parsers(sub) -> None:
    """info."""
    i = command(sub, "info", "recordings, subjects, frames, segment shares of a data set; or, "
                "with --moves, what moves in recordings of any format",
                "wooedtw info results/squat/dataset --ranges")
    i.add_argument("dataset", type=Path, help="a data set folder, or with --moves a source "
                   "of recordings (file, folder or manifest)")
    i.add_argument("--moves", action="store_true", help="the range of every marker axis, "
                   "angle component and raw triad axis, per side, largest first")
    i.add_argument("--format", choices=FORMATS, help="with --moves: the recordings' format "
                   "(default: ui-prmd with --movement, else from the files' endings)")
    _reading_args(i)
    i.add_argument("--top", type=int, default=15, help="with --moves: rows per kind")
    i.add_argument("--ranges", action="store_true", help="also per-joint motion ranges")
    i.add_argument("--segments", type=Path, metavar="PNG",
                   help="draw the segment signal of a sample of recordings with its segments "
                        "(and write the numbers to the same name with .csv)")
    i.add_argument("--sample", type=int, default=12, help="recordings drawn (--segments)")
    i.add_argument("--seed", type=int, default=1, help="seed of the sample (--segments)")


def _info(args) -> int:
    from ..data.info import joint_ranges, summary
    from ..data.recording import load

    if args.movement or args.moves:
        from ..data.readers import what_moves

        if args.top < 1:
            raise ValueError(f"--top: must be at least 1, got {args.top}")
        args.format = args.format or ("ui-prmd" if args.movement else _guess_format(
            args.dataset))
        r, opts, own = _reading(args)
        table = what_moves(args.format, args.dataset, opts,
                           own.as_dict() if own is not None else None, progress("read"))
        what = args.movement or args.dataset
        for kind, part in table.groupby("kind", sort=False):
            print(f"{kind}s of {what} that move most (range per recording: its 90th "
                  f"percentile over recordings, and the median):")
            print(part.head(args.top).drop(columns="kind").to_string(
                index=False, float_format="%.1f"))
        return 0
    ds = load(args.dataset)
    for key, value in summary(ds).items():
        print(f"{key:<40} {value}")
    if args.ranges:
        print(joint_ranges(ds).to_string(index=False, float_format="%.1f"))
    if args.segments:
        from ..study.plots import segment_signals

        if args.sample < 1:
            raise ValueError(f"--sample: must be at least 1, got {args.sample}")
        segment_signals(ds, args.segments, args.segments.with_suffix(".csv"), args.sample,
                        args.seed)
        print(f"wrote {args.segments} and {args.segments.with_suffix('.csv')}")
    return 0


def _guess_format(source: Path) -> str:
    """The format of a folder or file from its files' endings (--moves without
    --format)."""
    ends = {".c3d": "c3d", ".amc": "asf-amc", ".bvh": "bvh"}
    if source.is_file():
        found = {ends[source.suffix.lower()]} if source.suffix.lower() in ends else set()
    else:
        found = {ends[p.suffix.lower()] for p in source.rglob("*") if p.suffix.lower() in ends}
    if len(found) != 1:
        raise ValueError(f"{source}: say which format with --format ("
                         f"{'several found' if found else 'no .c3d, .amc or .bvh files'})")
    return found.pop()
