"""Commands on a finished study's results folder: ``templates`` (what the study hands
to an app), ``live`` (the live-sessions study) and ``animate`` (a recording beside its
reference)."""

from __future__ import annotations

from pathlib import Path

from .._messages import say
from ._common import _kv, _turning, command


def add_parsers(sub) -> None:
    """templates, live, animate."""
    tp = command(sub, "templates", "templates of a finished study, for live use",
                 "wooedtw templates results squat templates.json --fold 0 --choose-onset")
    tp.add_argument("results", type=Path, help="the study's results folder (results/)")
    tp.add_argument("actions", nargs="+", help="actions (folders under results/)")
    tp.add_argument("out", type=Path, help="templates JSON to write")
    made = tp.add_mutually_exclusive_group()
    made.add_argument("--fold", type=int, default=0,
                      help="fold whose reference and CMA-ES weights to take")
    made.add_argument("--all-subjects", action="store_true",
                      help="a reference and weights from every subject instead (runs CMA-ES)")
    tp.add_argument("--recursion", choices=["plain", "plw"], default=None,
                    help="the follower's recursion; its CMA-ES weights are the ones "
                         "optimised for it (plain: the study's weights-cma-plain.json; "
                         "default plain where the study has them, else plw, the paper's)")
    tp.add_argument("--mirror", nargs="*", default=[],
                    help="actions whose mirrored execution counts too (other leg or arm)")
    tp.add_argument("--iterations", type=int, default=300,
                    help="CMA-ES iterations (--all-subjects)")
    tp.add_argument("--turning", nargs=2, type=float, metavar=("LAG_S", "GAIN"),
                    help="the follower also compares each joint's turning (the study's "
                         "weights-cma-turning-plain.json; e.g. 0.1 4)")
    tp.add_argument("--assess", action="store_true",
                    help="also fit an assessor per action (correct / incorrect with "
                         "feedback) on the same subjects; needs results/<action>/incorrect")
    tp.add_argument("--choose-onset", action="store_true",
                    help="choose each template's onset_factor from --onset-grid on "
                         "continuous sessions of the same subjects, as the live study does "
                         "(about a minute); otherwise the monitor's default applies")
    tp.add_argument("--onset-grid", type=float, nargs="+", default=[0.4, 0.5, 0.6],
                    help="onset factors tried by --choose-onset")
    tp.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                    metavar="KEY=VALUE",
                    help="a MonitorConfig setting of the monitor the onset factors are "
                         "chosen for (e.g. detector=weighted)")

    lv = command(sub, "live", "the live-sessions study on a finished study's results",
                 "wooedtw live results m01 m03 m05 --out results/live --mirror m03")
    lv.add_argument("results", type=Path, help="the study's results folder (results/)")
    lv.add_argument("actions", nargs="+", help="actions (folders under results/)")
    lv.add_argument("--out", type=Path, required=True, help="folder for the tables")
    lv.add_argument("--mirror", nargs="*", default=[],
                    help="actions whose mirrored execution counts too (other leg or arm)")
    lv.add_argument("--turning", nargs=2, type=float, metavar=("LAG_S", "GAIN"),
                    help="followers on pose and turning (weights-cma-turning-plain.json)")
    lv.add_argument("--recursion", choices=["plain", "plw"], default="plain",
                    help="the follower's recursion, with the CMA-ES weights optimised for "
                         "it (plain: weights-cma-plain.json)")

    an = command(sub, "animate", "GIF: a recording beside its reference under OE-DTW and "
                 "WOOE-DTW, deviating joints in red",
                 "wooedtw animate results m01 m01_s02_e05_inc out.gif --uiprmd "
                 "../shared/data/ui-prmd")
    an.add_argument("results", type=Path, help="the study's results folder (results/)")
    an.add_argument("action", help="action (folder under results/)")
    an.add_argument("recording", help="recording id (correct or incorrect)")
    an.add_argument("out", type=Path, help="GIF to write")
    an.add_argument("--uiprmd", type=Path, default=None,
                    help="UI-PRMD folder (marker positions for the stick figures)")
    an.add_argument("--deviation", type=float, default=20.0,
                    help="degrees from the matched reference frame that turn a joint red")
    an.add_argument("--fps", type=float, default=20.0, help="frames per second of the GIF")
    an.add_argument("--view", default="auto", help="side, front, both, or auto: from the "
                    "plane the repetition moves in")
    an.add_argument("--caption", default="", help="a line under the panels (a verdict)")


def _templates(args) -> int:
    from ..data.files import writable_parent
    from ..live.monitor import MonitorConfig
    from ..live.templates_file import save_templates
    from ..study.deploy import assessors_of_study, onset_factors_of_study, templates_of_study

    writable_parent(args.out)  # before the work (minutes with --all-subjects)
    fold = None if args.all_subjects else args.fold
    if args.recursion is None:  # plain where the study optimised weights for it
        from ..study.layout import Results

        layout = Results(args.results)
        plain = fold is None or all(
            Path(layout.action_files(a, [fold], variants=("plain",)).weights["plain"][fold]
                 ).is_file() for a in args.actions)
        args.recursion = "plain" if plain else "plw"
        if not plain:
            say(f"templates: no plain-recursion weights of fold {fold} (a study without "
                "sessions): the follower uses the paper's (plw, weights-cma.json)")
    config = MonitorConfig.from_dict(dict(args.settings), "--set")
    templates, clf = templates_of_study(args.results, args.actions, fold, args.mirror,
                                        args.iterations, _turning(args), args.recursion)
    if args.choose_onset:
        templates, _ = onset_factors_of_study(
            args.results, templates, clf, fold, tuple(args.onset_grid), config=config,
            progress=say)
    assessors = assessors_of_study(args.results, templates, fold, say) if args.assess else []
    save_templates(templates, args.out, clf, assessors, config,
                   tuple(args.onset_grid) if args.choose_onset else None,
                   {"results": str(args.results), "fold": fold, "recursion": args.recursion})
    print(f"wrote {args.out}: {', '.join(t.action for t in templates)} "
          f"({'all subjects' if fold is None else f'fold {fold}'}"
          f"{', with assessors' if assessors else ''})")
    return 0


def _live(args) -> int:
    from ..study.layout import Results
    from ..study.live_sessions import run_files

    layout = Results(args.results)
    turning = _turning(args)
    variants = {args.recursion} | ({"turning-plain"} if turning else set())
    files = {a: layout.action_files(a, variants=sorted(variants)) for a in args.actions}
    tables = run_files(files, args.out, args.mirror, progress=say,
                       turning=turning, recursion=args.recursion)
    print(tables["summary"].T.to_string(header=False))
    return 0


def _animate(args) -> int:
    from ..data.files import writable_parent
    from ..study.animate import animate_recording

    writable_parent(args.out)
    out = animate_recording(args.results, args.action, args.recording, args.out, args.uiprmd,
                            args.caption, deviation_deg=args.deviation, fps=args.fps,
                            view=args.view)
    print(f"wrote {out}")
    return 0
