"""Commands of the study's stages on one action: ``folds``, ``reference``, ``weights``,
``score``, ``aggregate``, ``latency``; and of finished runs: ``compare``, ``regress``,
``verify``."""

from __future__ import annotations

import textwrap
from pathlib import Path

from ._common import _kv, command


def _fold_args(sp) -> None:
    """A data set, its folds CSV and the fold."""
    sp.add_argument("dataset", type=Path, help="data set folder")
    sp.add_argument("folds", type=Path, help="folds CSV from 'wooedtw folds'")
    sp.add_argument("--fold", type=int, required=True, help="the fold (0 to folds - 1)")


#: `wooedtw verify --help`: the rules it compares by (study.verify has them in full)
VERIFY_RULES = (
    "Compare every CSV/JSON table under REPORTS with the file of the same path under "
    "RESULTS, cell by cell, and say per table: agree exactly, agree within the seed spread, "
    "differ (with its first differing cell), missing from the run; tables only in the run "
    "are listed, not compared. A cell agrees exactly when both texts are equal or name the "
    "same number. Where a table has a column sd_seeds (sd over CMA-ES seeds of the fold "
    "mean), a cell of mean agrees within the seed spread when |run - published| <= 2 x "
    "sd_seeds (a column <name>_sd_seeds does the same for <name>, a headline's sd over "
    "seeds for its mean over fractions). Timings (latency.csv, timing.csv, microseconds "
    "per frame) are listed, not compared; figures are skipped, the CSV behind each is "
    "compared; published.json and provenance.json are records, not tables. Exit 0 when "
    "everything agrees, 1 when a table differs or is missing, 2 on bad arguments.")


def add_parsers(sub) -> None:
    """folds, reference, weights, score, aggregate, latency, compare, regress, verify."""
    f = command(sub, "folds", "subject-grouped k-fold split of a data set",
                "wooedtw folds results/squat/dataset results/squat/folds.csv --folds 5")
    f.add_argument("dataset", type=Path, help="data set folder")
    f.add_argument("out", type=Path, help="CSV to write (recording, subject, fold)")
    f.add_argument("--folds", type=int, default=5, help="number of folds")
    f.add_argument("--seed", type=int, default=1, help="seed of the split")

    r = command(sub, "reference", "choose the reference recording of a fold",
                "wooedtw reference results/squat/dataset results/squat/folds.csv --fold 0 "
                "ref0.json")
    _fold_args(r)
    r.add_argument("out", type=Path, help="JSON to write")
    r.add_argument("--choice", default="medoid",
                   help="'medoid', 'medoid-normalised' (by path length) or a recording id")

    w = command(sub, "weights", "joint weights of a fold: variance or CMA-ES",
                "wooedtw weights results/squat/dataset results/squat/folds.csv --fold 0 "
                "w0.json --method cma --reference ref0.json --set iterations=50")
    _fold_args(w)
    w.add_argument("out", type=Path, help="JSON to write")
    w.add_argument("--method", required=True, choices=["variance", "cma"],
                   help="the variance rule or CMA-ES on the training recordings")
    w.add_argument("--reference", type=Path, help="reference JSON (cma)")
    w.add_argument("--history", type=Path, help="CSV of the fitness per iteration (cma)")
    w.add_argument("--set", dest="settings", type=_kv, action="append", default=[],
                   metavar="KEY=VALUE", help="a CMAConfig setting (JSON value): "
                   "iterations, popsize, parents, sigma0, x0, seed, dtype, fractions")

    sc = command(sub, "score", "quality of every method on a fold's test recordings",
                 "wooedtw score results/squat/dataset results/squat/folds.csv --fold 0 "
                 "s0.csv --reference ref0.json --variance wv0.json --cma w0.json")
    _fold_args(sc)
    sc.add_argument("out", type=Path, help="CSV to write")
    sc.add_argument("--reference", type=Path, required=True, help="reference JSON")
    sc.add_argument("--variance", type=Path, required=True, help="variance weights JSON")
    sc.add_argument("--cma", type=Path, required=True, help="CMA-ES weights JSON")
    sc.add_argument("--fractions", type=float, nargs="+",
                    help="shares of each test recording observed (default: the paper's "
                         "0.05 to 1 in steps of 0.05)")
    sc.add_argument("--diagonal-weight", type=float, default=2.0,
                    help="weight of a diagonal step (oe-diagonal)")
    sc.add_argument("--methods", nargs="+", help="methods to score (default: the paper's "
                    "six: dtw oe oe-diagonal oe-plw oe-plw-variance wooe)")

    a = command(sub, "aggregate", "mean and spread over folds of score tables",
                "wooedtw aggregate results/squat/fold-*/scores.csv summary.csv")
    a.add_argument("scores", type=Path, nargs="+", help="score CSVs of 'wooedtw score'")
    a.add_argument("out", type=Path, help="summary CSV to write")

    lt = command(sub, "latency", "per-frame update and backtrace times",
                 "wooedtw latency results/squat/dataset results/squat/folds.csv --fold 0 "
                 "latency.csv --reference ref0.json --weights w0.json")
    _fold_args(lt)
    lt.add_argument("out", type=Path, help="CSV to write")
    lt.add_argument("--reference", type=Path, required=True, help="reference JSON")
    lt.add_argument("--weights", type=Path, help="weights JSON (default: uniform)")
    lt.add_argument("--repeats", type=int, default=3, help="timed runs per recording")

    cp = command(sub, "compare", "two finished runs side by side, paired per recording "
                 "(e.g. two reference choices)",
                 "wooedtw compare results-a results-b squat --labels medoid first --out cmp")
    cp.add_argument("run_a", type=Path, help="results folder of the first run")
    cp.add_argument("run_b", type=Path, help="results folder of the second run")
    cp.add_argument("actions", nargs="+", help="actions (folders under both)")
    cp.add_argument("--labels", nargs=2, default=["a", "b"], help="names of the two runs")
    cp.add_argument("--out", type=Path, default=None,
                    help="folder for comparison.csv and references.csv (default: none, "
                         "printed only)")

    rg = command(sub, "regress", "fail if quality fell below a baseline summary",
                 "wooedtw regress results/squat/summary.csv tests/baselines/ci-squat.csv "
                 "--tolerance 0.01")
    rg.add_argument("current", type=Path, help="summary.csv of this run")
    rg.add_argument("baseline", type=Path, help="committed baseline summary.csv")
    rg.add_argument("--tolerance", type=float, default=0.02,
                    help="largest allowed drop of a mean quality")
    rg.add_argument("--accept", action="store_true",
                    help="make the current summary the new baseline instead of checking")

    vf = command(sub, "verify", "a finished run's tables against published ones, cell by "
                 "cell", "wooedtw verify results/squat reports/squat")
    vf.description = textwrap.fill(VERIFY_RULES, 88)  # the formatter keeps it as given
    vf.add_argument("results", type=Path, metavar="RESULTS",
                    help="the run's folder, e.g. results/squat")
    vf.add_argument("reports", type=Path, metavar="REPORTS",
                    help="the published folder, e.g. reports/squat")
    vf.add_argument("--show", type=int, default=10, metavar="N",
                    help="list the first N tables that differ (default 10)")


def _folds(args) -> int:
    from ..data.files import writable_parent
    from ..study.training import make_folds

    writable_parent(args.out)

    table = make_folds(args.dataset, args.out, args.folds, args.seed)
    print(f"wrote {args.out}: {table['fold'].value_counts().sort_index().tolist()} "
          "test recordings per fold")
    return 0


def _reference(args) -> int:
    from ..data.files import writable_parent
    from ..study.training import choose_reference

    writable_parent(args.out)

    rid = choose_reference(args.dataset, args.folds, args.fold, args.out, args.choice)
    print(f"fold {args.fold}: reference {rid}")
    return 0


def _weights(args) -> int:
    from .. import study
    from ..data.files import writable_parent

    writable_parent(args.out)  # before the work (minutes of CMA-ES)

    if args.method == "variance":
        study.variance_weights(args.dataset, args.folds, args.fold, args.out)
    else:
        if args.reference is None:
            raise ValueError("--reference: required for --method cma")
        study.cma_weights(args.dataset, args.folds, args.fold, args.reference, args.out,
                          args.history, dict(args.settings))
    print(f"fold {args.fold}: {args.method} weights written to {args.out}")
    return 0


def _score(args) -> int:
    from ..data.files import writable_parent
    from ..study.measures import score

    writable_parent(args.out)

    table = score(args.dataset, args.folds, args.fold, args.reference, args.variance,
                  args.cma, args.out, args.fractions, args.diagonal_weight, args.methods)
    print(f"fold {args.fold}: {len(table)} scores written to {args.out}")
    return 0


def _aggregate(args) -> int:
    from ..data.files import writable_parent
    from ..study.measures import aggregate

    writable_parent(args.out)

    table = aggregate(args.scores, args.out)
    print(table.to_string(index=False, float_format="%.3f"))
    return 0


def _latency(args) -> int:
    from ..data.files import writable_parent
    from ..study.measures import latency

    writable_parent(args.out)

    table = latency(args.dataset, args.folds, args.fold, args.reference, args.out,
                    args.weights, args.repeats)
    print(table.to_string(index=False, float_format="%.2f"))
    return 0


def _compare(args) -> int:
    from ..study.runs import compare_runs

    comparison, references = compare_runs(args.run_a, args.run_b, args.actions, args.labels,
                                          args.out)
    print(comparison.round(4).to_string(index=False))
    print(references.to_string(index=False))
    return 0


def _regress(args) -> int:
    from ..study.regress import accept, check

    if args.accept:
        accept(args.current, args.baseline)
        print(f"accepted {args.current} as the new baseline {args.baseline}")
        return 0
    passed, report = check(args.current, args.baseline, args.tolerance)
    print(report)
    return 0 if passed else 1


def _verify(args) -> int:
    from ..study.verify import verify

    if args.show < 0:
        raise ValueError(f"--show: must be 0 or more, got {args.show}")
    report = verify(args.results, args.reports)
    print(report.text(args.show))
    return 0 if report.agrees else 1
