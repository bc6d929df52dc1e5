"""Commands that make what the live monitor is given: ``sessions`` with truth to try
it on, and templates of one's own executions (``templates-from``)."""

from __future__ import annotations

from pathlib import Path

from .._messages import say
from ._common import _kv, command


def add_parsers(sub) -> None:
    """sessions, templates-from."""
    ss = command(sub, "sessions", "a continuous session of one subject, with truth",
                 "wooedtw sessions results/squat/dataset session-s02/ --subject s02")
    ss.add_argument("datasets", type=Path, nargs="+", help="data set folders, one per action")
    ss.add_argument("out", type=Path, help="folder to write (frames.csv, truth.csv, "
                                           "repetitions.csv)")
    ss.add_argument("--subject", required=True, help="the subject whose recordings the "
                    "session strings together")
    ss.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a SessionConfig setting (JSON value)")

    tf = command(sub, "templates-from", "templates from one's own annotated executions (no "
                 "study needed), for live use",
                 "wooedtw templates-from ingested templates.json --recordings p1_s1")
    tf.add_argument("executions", type=Path, nargs="+", help="folders of executions: what "
                    "'wooedtw ingest --annotations' wrote, or data set folders (one action "
                    "each)")
    tf.add_argument("out", type=Path, help="templates JSON to write")
    tf.add_argument("--recordings", nargs="+", default=[], help="only the executions cut "
                    "from these recordings (ids, as the ingest named them), e.g. one session "
                    "for templates, the others to test on")
    tf.add_argument("--use", default="first", help="which executions become templates: "
                    "first (of each execution type), first:K, all, or ids (comma "
                    "separated)")
    tf.add_argument("--weights", default="consistency",
                    choices=["consistency", "movement", "uniform", "variance", "cma"],
                    help="joint weights: how far each joint moves discounted by how "
                         "differently the other executions move it (consistency, the "
                         "default), how far it moves, uniform, the variance rule, or CMA-ES "
                         "on the other executions")
    tf.add_argument("--iterations", type=int, default=300, help="CMA-ES iterations "
                    "(--weights cma)")
    tf.add_argument("--mirror", nargs="*", default=[],
                    help="actions whose mirrored execution counts too (other leg or arm)")
    tf.add_argument("--classifier", action="store_true",
                    help="also fit an action classifier on the executions (two actions or "
                         "more); the monitor lets it rename only on evidence")
    tf.add_argument("--sessions", type=Path, nargs="*", default=[],
                    help="sessions with truth to choose each action's onset factor on (the "
                         "sessions/<recording> folders of an ingest)")
    tf.add_argument("--onset-grid", type=float, nargs="+", default=None,
                    help="onset factors tried with --sessions")
    tf.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE", help="a MonitorConfig setting saved with the "
                                              "templates")


#: the onset factors templates-from --sessions tries where --onset-grid names none
ONSET_GRID = (0.3, 0.4, 0.5, 0.6)


def _sessions(args) -> int:
    from ..data.files import atomic_write_csv, atomic_write_text, writable_parent
    from ..data.recording import load
    from ..data.sessions import SessionConfig, make_session

    writable_parent(args.out, folder=True)  # before the work, not after it
    datasets = {}
    for path in args.datasets:
        ds = load(path)
        datasets[ds.action if ds.action not in datasets else path.name] = ds
    cfg = SessionConfig.from_dict(dict(args.settings), "--set")
    sess = make_session(datasets, args.subject, cfg)
    args.out.mkdir(parents=True, exist_ok=True)
    flat = sess.stream().reshape(sess.n_frames, -1)  # unmeasured joints as nan
    atomic_write_text(args.out / "frames.csv",
                      "".join(",".join(f"{v:.7f}" for v in row) + "\n" for row in flat))
    atomic_write_csv(args.out / "truth.csv", sess.truth_table())
    atomic_write_csv(args.out / "repetitions.csv", sess.intervals())
    print(f"wrote {args.out}: {sess.n_frames} frames at {sess.frame_rate:g} Hz, "
          f"{len(sess.recordings)} repetitions of {', '.join(sess.actions)}")
    return 0


def _templates_from(args) -> int:
    from ..data.files import writable_parent
    from ..data.sessions import load_session
    from ..fitting.onsets import onset_factors_on_sessions, sessions_fit
    from ..fitting.weights import own_weights_of
    from ..live.classify import ActionClassifier
    from ..live.monitor import MonitorConfig
    from ..live.own import execution_sets, own_templates
    from ..live.templates_file import save_templates

    writable_parent(args.out)
    if args.iterations < 1:
        raise ValueError(f"--iterations: must be at least 1, got {args.iterations}")
    config = MonitorConfig.from_dict(dict(args.settings), "--set")
    if args.onset_grid is not None and not args.sessions:
        raise ValueError("--onset-grid: only with --sessions (the sessions to choose the "
                         "onset factors on)")
    grid = tuple(args.onset_grid or ONSET_GRID)
    if not all(0 < g < 10 for g in grid):
        raise ValueError(f"--onset-grid: factors must be in (0, 10), got {list(grid)}")
    sessions = [load_session(p) for p in args.sessions]  # before the work
    datasets = execution_sets(args.executions, args.recordings)
    use = args.use if args.use in ("first", "all") or args.use.startswith("first:") \
        else [u.strip() for u in args.use.split(",") if u.strip()]
    weights = own_weights_of(datasets, use, args.weights, args.iterations, say)
    templates = own_templates(datasets, use, weights, args.mirror, warn=say)
    clf = None
    if args.classifier:
        clf = ActionClassifier.fit({a: [r.rotations for r in ds]
                                    for a, ds in datasets.items()})
    if sessions:
        sessions_fit(templates, sessions, args.sessions)
        templates = onset_factors_on_sessions(templates, sessions, grid, config, clf, say)
    else:
        grid = None
        say(f"templates-from: onset factors are the monitor's default {config.onset_factor:g}"
            " (no --sessions to choose them on)")
    save_templates(templates, args.out, clf, (), config, grid,
                   {"executions": [str(p) for p in args.executions], "use": args.use,
                    "weights": args.weights})
    print(f"wrote {args.out}: {len(templates)} templates ("
          f"{', '.join(f'{t.action} {t.reference_id}' for t in templates)})")
    return 0
