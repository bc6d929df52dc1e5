"""The study's stages as functions of files: what the workflow rules and the CLI call.

Each stage reads its inputs, makes one call into the library and writes its outputs
atomically; a bad input raises ValueError naming the file and the problem.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from .._messages import progress as _progress
from .._messages import say
from ..data import features as data_features
from ..data import readers, synth
from ..data.annotations import AnnotationFormat
from ..data.continuous import read_annotated
from ..data.files import atomic_write_csv, atomic_write_text
from ..data.imu import ImuRepresentation
from ..data.mirroring import Reflection
from ..data.readers import physio_imu
from ..data.recording import Dataset, load, save
from ..data.segmenting import PhaseRule, SegmentSignal
from ..data.sides import to_one_side
from ..data.skeleton import SQUAT_SEGMENTS
from ..dtw.alignment import align, local_cost
from ..dtw.batch import prefix_length
from . import folds as folds_mod
from . import headline, scoring, tempo, timing
from . import weights as weights_mod
from .layout import Results, read_folds, read_json, read_reference, read_weights


def read_weights_values(path, ds: Dataset) -> np.ndarray:
    """The joint weights of a weights file, checked against the data set's joints."""
    return read_weights(path, ds).values


def write_json(path, doc: dict) -> None:
    atomic_write_text(path, json.dumps(doc, indent=2) + "\n")


# --------------------------------------------------------------------------- stages


def make_dataset(source: Mapping, out) -> Dataset:
    """Generate or ingest the recordings of one motor action, as `source` describes:
    ``{"source": "synthetic", "synth": {...}}`` or a format of `wooedtw.data.readers`
    with its path, the common reading options (`ReadOptions`: ``frame_rate``, ``units``,
    ``subject``, ``joints``, ``max_gap``), the format's own (e.g. ``movement`` of
    ui-prmd, ``vectors`` of c3d) and the segments (``segments``, ``signal``,
    ``phase_rule``, ``min_share``): e.g. ``{"source": "ui-prmd", "path": ...,
    "movement": "m01"}``, ``{"source": "bvh", "path": ..., "segments": [...],
    "joint_map": {...}}``, ``{"source": "table", "path": ..., "frame_rate": 100}``."""
    kind = source.get("source")
    name = source.get("name", "action")
    segments = tuple(source.get("segments", SQUAT_SEGMENTS))
    if kind == "synthetic":
        ds = synth.generate(synth.SquatConfig.from_dict(source.get("synth"),
                                                        f"actions.{name}.synth"),
                            progress=_progress("synth"),
                            correctness=source.get("correctness", "correct"))
    else:
        if kind not in readers.READERS:
            raise ValueError(f"source: unknown kind {kind!r} (synthetic, "
                             f"{', '.join(readers.READERS)})")
        r = readers.reader(kind)
        opts, own = reading_options(r, source, f"actions.{name}")
        rule = source.get("phase_rule")
        spec = readers.DatasetSpec(name, segments, SegmentSignal.from_dict(
            source.get("signal"), r.default_signal), PhaseRule(**rule) if rule else None,
                                   float(source.get("min_share", 1.0)))
        if source.get("annotations"):  # whole recordings: the executions of one label
            ds = executions_of_source(r, source, opts, own, name)
        else:
            extra = {"joint_map": source.get("joint_map")} if kind == "bvh" else {}
            ds = r.dataset(source["path"], spec, opts, own, progress=_progress("ingest"),
                           report=say, **extra).renamed(name)
    if source.get("mirror_axes"):
        ds = replace(ds, reflection=Reflection.of(
            ds.joint_names, source["mirror_axes"], f"stated in actions.{name}.mirror_axes"))
    if source.get("one_side"):
        ds = one_side(ds, name)
    for key, settings in dict(source.get("features") or {}).items():
        if key != "turning":
            raise ValueError(f"features: unknown feature {key!r} (known: turning)")
        ds = data_features.with_turning(ds, **dict(settings or {}))
    save(ds, out)
    return ds


#: keys of a workflow source that are not reading options
_SOURCE_KEYS = {"source", "name", "path", "segments", "signal", "phase_rule", "min_share",
                "joint_map", "mirror_axes", "one_side", "features", "synth", "exercise",
                "subjects", "min_range", "annotations", "representation", "options",
                "found_templates",
                "label", "annotation_format", "signals"}


def executions_of_source(r, source: Mapping, opts, own, name: str) -> Dataset:
    """A source of whole recordings with an annotation table: the executions of its label
    ``label`` (default: the action's name), as ``wooedtw ingest --annotations`` cuts
    them, for the per-action study (folds, references, CMA-ES)."""
    fmt = AnnotationFormat.from_dict(source.get("annotation_format"),
                                     f"actions.{name}.annotation_format")
    signals = {str(k): SegmentSignal.from_dict(v)
               for k, v in dict(source.get("signals") or {}).items()}
    datasets, _ = read_annotated(r.name, source["path"], source["annotations"], opts,
                                 own.as_dict() if own is not None else None, fmt, signals,
                                 progress=_progress("read"), say=say)
    label = source.get("label") or name
    if label not in datasets:
        raise ValueError(f"actions.{name}.label: {label!r} is not a label of "
                         f"{source['annotations']} ({', '.join(datasets)})")
    return datasets[label].renamed(name)


def reading_options(r, source: Mapping, where: str):
    """The common and the format's own reading options of a workflow source (its keys
    other than `_SOURCE_KEYS`), each refused by its key path where bad."""
    from dataclasses import fields

    common = {f.name for f in fields(readers.ReadOptions)}
    mine = {f.name for f in fields(r.options)} if r.options is not None else set()
    given = {k: v for k, v in source.items() if k not in _SOURCE_KEYS}
    given |= dict(source.get("representation") or {}) | dict(source.get("options") or {})
    # the schema fills in every key of every format: another format's key is refused only
    # where it was set to something else than its default
    defaults = {f.name: f.default for c in readers.option_classes() for f in fields(c)}
    for key in sorted(set(given) - common - mine):
        value = given.pop(key)
        if key in defaults and value not in (defaults[key], list(defaults[key]) if isinstance(
                defaults[key], tuple) else defaults[key]):
            raise ValueError(f"{where}.{key}: not an option of format {r.name} (common: "
                             f"{sorted(common)}; its own: {sorted(mine)})")
    opts = readers.ReadOptions.from_dict({k: v for k, v in given.items() if k in common},
                                         where)
    own = r.own_options({k: v for k, v in given.items() if k in mine}, where)
    return opts, own


def one_side(ds: Dataset, name: str) -> Dataset:
    """`wooedtw.data.sides.to_one_side`, each recording's side said in the log."""
    ds, table = to_one_side(ds)
    say(ds.mirror().describe())
    flipped = table[table["mirrored"]]
    who = flipped["subject"].value_counts().sort_index()
    say(f"{name}: leading side from {table['pair'].iloc[0]}: {len(table) - len(flipped)} "
        f"recordings kept as recorded, {len(flipped)} mirrored "
        f"({', '.join(f'{s} x{n}' for s, n in who.items()) or 'none'})")
    for row in table.itertuples():
        say(f"{name}: {row.recording}: {row.side} side leads ({row.left_deg:.0f} / "
            f"{row.right_deg:.0f} deg){', mirrored' if row.mirrored else ''}")
    return ds


def make_physio(source: Mapping, dataset_out, templates_out, sessions_out) -> Dataset:
    """One exercise of the physiotherapy data set (``{"source": "physio-imu", "path": ...,
    "exercise": 5, "representation": {...}, "min_range": 5, "found_templates": 2}``): its
    test executions (a data set), the template sessions' chosen templates (with
    `found_templates` > 0 also that many more per type found in the template sessions)
    and the test sessions with truth (`wooedtw.data.physio_imu`)."""
    rep = ImuRepresentation.from_dict(source.get("representation"),
                                      f"actions.{source.get('name', '?')}.representation")
    ds, tm, sessions = physio_imu.read_exercise(
        source["path"], int(source.get("exercise", 1)), rep,
        tuple(source.get("subjects") or physio_imu.SUBJECTS),
        min_range=float(source.get("min_range", 5.0)), progress=say,
        found=int(source.get("found_templates", 0)))
    name = source.get("name", ds.action)
    ds, tm = ds.renamed(name), tm.renamed(name)
    physio_imu.write_exercise(ds, tm, sessions, dataset_out, templates_out, sessions_out)
    return ds


def make_folds(dataset, out, n_folds: int = 5, seed: int = 1) -> pd.DataFrame:
    table = folds_mod.make_folds(load(dataset), n_folds, seed)
    atomic_write_csv(out, table)
    return table


def choose_reference(dataset, folds, fold: int, out, choice: str = "medoid",
                     ks: Sequence[int] = (3, 5)) -> str:
    """The fold's reference (`scoring.choose_reference`) and, from the same cost matrix,
    its k references for every k in `ks` (k-medoids, `scoring.choose_references`; none for
    an explicit reference id), into one JSON file."""
    ds = load(dataset)
    ids = scoring.training_ids(read_folds(folds, ds), fold)
    cost = (scoring.pairwise_costs(ds, ids, choice == "medoid-normalised", say)
            if choice in scoring.MEDOIDS else None)
    rid, total = scoring.choose_reference(ds, ids, choice, say, cost)
    refs = {} if cost is None else scoring.choose_references(
        ds, ids, [k for k in ks if k <= len(ids)], cost=cost)
    write_json(out, {"fold": fold, "reference": rid, "choice": choice,
                     "summed_dtw_cost": None if np.isnan(total) else total,
                     "references": {str(k): v for k, v in refs.items()}})
    return rid


def variance_weights(dataset, folds, fold: int, out) -> np.ndarray:
    ds = load(dataset)
    train = [ds[r] for r in scoring.training_ids(read_folds(folds, ds), fold)]
    w = weights_mod.variance_weights(train)
    write_json(out, {"fold": fold, "method": "variance", "joint_names": list(ds.joint_names),
                     "weights": w.tolist()})
    return w


def cma_weights(dataset, folds, fold: int, reference, out, history=None,
                settings: Mapping | None = None, recursion: str = "plw",
                diagonal_weight: float = 2.0, features: str | None = None,
                feature_settings: Mapping | None = None) -> np.ndarray:
    """CMA-ES weights of a fold, optimised for `recursion` (the paper: "plw"); with
    `features` ("turning", "pca") for that representation of the data
    (`features.represent`, fit on the fold's training recordings)."""
    ds = load(dataset)
    train_ids = scoring.training_ids(read_folds(folds, ds), fold)
    if features:
        ds = data_features.represent(ds, features, feature_settings, train_ids)
    train = [ds[r] for r in train_ids]
    ref = ds[read_reference(reference, ds)]
    cfg = weights_mod.CMAConfig.from_dict(dict(settings or {}))
    pairs = [(r.rotations, ref.rotations, r.segments, ref.segments)
             for r in train if r.id != ref.id]
    res = weights_mod.optimise_weights(pairs, cfg, progress=lambda m: say(f"fold {fold} {m}"),
                           **scoring.recursion_kwargs(recursion, diagonal_weight))
    if history is not None:
        atomic_write_csv(history, pd.DataFrame(res.history).assign(fold=fold))
    write_json(out, {"fold": fold, "method": "cma", "joint_names": list(ds.joint_names),
                     "weights": res.weights.tolist(), "fitness": res.fitness,
                     "initial_fitness": res.initial_fitness, "reference": ref.id,
                     "recursion": recursion, "features": features or "pose",
                     "settings": cfg.as_dict()})
    return res.weights


def score(dataset, folds, fold: int, reference, variance, cma, out,
          fractions: Sequence[float] | None = None, diagonal_weight: float = 2.0,
          methods: Sequence[str] | None = None, cma_variants: Mapping | None = None,
          extensions: Mapping | None = None, grid_out=None) -> pd.DataFrame:
    """Score a fold; `cma_variants` maps a recursion ("plain", ...) or a representation
    and recursion ("turning-plain", ...) to its CMA-ES weights file, for the ablation
    grid and the extensions (`methods` then names their methods; the several-reference
    ones read the fold's k-medoids from the reference file), `extensions` the config's
    settings of the representations (``turning``, ``pca``) and of the ``band``. With
    `grid_out`, every method's rows go there and `out` keeps the paper's six, so that a
    grid run leaves the protocol's tables as the protocol makes them."""
    ds = load(dataset)
    table = read_folds(folds, ds)
    ext = dict(extensions or {})
    wanted = ({scoring.ALL_METHODS[m].features for m in methods or ()}
              & set(data_features.REPRESENTATIONS))
    train = scoring.training_ids(table, fold)
    variants = {k: data_features.represent(ds, k, ext.get(k), train) for k in wanted}
    weights = {"variance": read_weights_values(variance, ds), "cma": read_weights_values(cma, ds)}
    for variant, path in (cma_variants or {}).items():
        kind = variant.split("-")[0]
        weights[f"cma-{variant}"] = read_weights_values(path, variants.get(kind, ds))
    ref_doc = read_json(reference, "reference")
    refs = {int(k): v for k, v in (ref_doc.get("references") or {}).items()}
    table = scoring.score_fold(ds, table, fold, read_reference(reference, ds),
                       weights, fractions=fractions or scoring.FRACTIONS,
                       diagonal_weight=diagonal_weight, methods=methods, variants=variants,
                       references=refs or None, band=ext.get("band"))
    if grid_out is not None:  # the grid's own table; the protocol's keeps its six methods
        atomic_write_csv(grid_out, table)
        table = table[table.method.isin(scoring.METHODS)].reset_index(drop=True)
    atomic_write_csv(out, table)
    return table


def aggregate(scores: Sequence, out, combined=None, paired=None,
              headline_csv=None) -> pd.DataFrame:
    """Summary over folds into `out`; optionally all scores in one table (`combined`), the
    paired Wilcoxon tests per recording (`paired`) and the headline table (methods ranked,
    `headline_csv`)."""
    frames = []
    for p in scores:
        try:
            t = pd.read_csv(p)
        except FileNotFoundError:
            raise ValueError(f"{p}: missing (score table)") from None
        except IsADirectoryError:
            raise ValueError(f"{p}: is a folder, expected a score table") from None
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise ValueError(f"{p}: not a score table ({str(exc).splitlines()[0]})") from None
        lacking = [c for c in ("method", "fraction", "fold", "quality") if c not in t.columns]
        if lacking:
            raise ValueError(f"{p}: not a score table of 'wooedtw score' (no column "
                             f"{lacking[0]!r})")
        if not all(pd.api.types.is_numeric_dtype(t[c]) for c in ("fraction", "quality")):
            raise ValueError(f"{p}: columns fraction and quality must hold numbers")
        frames.append(t)
    allscores = pd.concat(frames, ignore_index=True)
    if allscores.empty:
        raise ValueError(f"{scores[0]}: no scores (an empty table)")
    table = scoring.aggregate(allscores)
    if combined is not None:
        atomic_write_csv(combined, allscores)
    if paired is not None:
        atomic_write_csv(paired, scoring.paired_tests(allscores))
    if headline_csv is not None:
        atomic_write_csv(headline_csv, headline.study_headline(table))
    atomic_write_csv(out, table)
    return table


def latency(dataset, folds, fold: int, reference, out, weights=None, repeats: int = 3,
            reference_lengths: Sequence[int] = (100, 200, 400, 600, 800, 1000)) -> pd.DataFrame:
    ds = load(dataset)
    table_f = read_folds(folds, ds)
    ref = ds[read_reference(reference, ds)]
    w = read_weights_values(weights, ds) if weights else None
    queries = [ds[r].rotations for r in scoring.test_ids(table_f, fold)]
    table = timing.measure(ref.rotations, queries, w, repeats=repeats,
                    reference_lengths=reference_lengths).assign(fold=fold)
    atomic_write_csv(out, table)
    return table


def segment_figure(dataset, png, csv, sample: int = 12, seed: int = 1) -> Path:
    """The segment-signal figure of a data set (PNG + CSV): a sample of recordings, each
    signal with its segments shaded."""
    from . import plots as fig  # matplotlib: loaded when a figure is drawn

    fig.segment_signals(load(dataset), png, csv, sample, seed)
    return Path(png)


def figures(dataset, folds, scores, cma: Sequence, variance: Sequence, histories: Sequence,
            latency_csv, reference, outdir, example_fraction: float = 1.0) -> list[Path]:
    """All figures of one motor action into `outdir` (PNG + CSV each); returns the PNGs."""
    from . import plots as fig  # matplotlib: loaded when a figure is drawn

    out = Path(outdir)
    ds = load(dataset)
    table = pd.read_csv(scores)
    pngs = []
    for name, (methods, title) in fig.COMPARISONS.items():
        fig.quality_curves(table, methods, f"{ds.action}: {title}", out / f"{name}.png",
                           out / f"{name}.csv")
        pngs.append(out / f"{name}.png")
    rows = []
    for kind, files in (("cma", cma), ("variance", variance)):
        for path in files:
            doc = read_json(path, "weights")
            rows += [(kind, doc["fold"], j, w) for j, w in zip(doc["joint_names"],
                                                               doc["weights"], strict=True)]
    weights = pd.DataFrame(rows, columns=["method", "fold", "joint", "raw_weight"])
    # only relative weights matter to the alignment (scaling all of them scales every
    # cost alike), so each fold's vector is shown divided by its mean
    weights["weight"] = weights["raw_weight"] / weights.groupby(
        ["method", "fold"])["raw_weight"].transform("mean")
    fig.joint_weights(weights, out / "joint_weights.png", out / "joint_weights.csv")
    pngs.append(out / "joint_weights.png")
    hist = pd.concat([pd.read_csv(h) for h in histories], ignore_index=True)
    fig.convergence(hist, out / "cma_convergence.png", out / "cma_convergence.csv")
    pngs.append(out / "cma_convergence.png")
    fig.latency(pd.read_csv(latency_csv), out / "latency.png", out / "latency.csv")
    pngs.append(out / "latency.png")
    if set(table.method) - set(fig.COMPARISONS["fig2_dtw_vs_oe"][0]) - {
            m for ms, _ in fig.COMPARISONS.values() for m in ms}:
        fig.ablation_grid(table, scoring.GRID, out / "ablation.png", out / "ablation.csv")
        pngs.append(out / "ablation.png")
    if set(table.method) & set(scoring.EXTENSIONS):
        shown = [m for m in ("oe-cma", "wooe", *scoring.EXTENSIONS) if m in set(table.method)]
        fig.extensions(table, shown, out / "extensions.png", out / "extensions.csv")
        pngs.append(out / "extensions.png")
    present = [m for m in ("oe", "oe-plw", "wooe", "wooe-nm", "sym2-cma", "oe-cma",
                           "oe-cma-band", "wooe-band") if m in set(table.method)]
    fig.end_errors(table, present, out / "end_error.png", out / "end_error.csv")
    pngs.append(out / "end_error.png")
    # the paper's Fig. 3: one test recording of the reference's fold
    ref_doc = read_json(reference, "reference")
    fold = int(ref_doc["fold"])
    ref = ds[read_reference(reference, ds)]
    q = ds[scoring.test_ids(read_folds(folds, ds), fold)[0]]
    n = prefix_length(q.n_frames, example_fraction)
    w = np.asarray(read_json(cma[fold], "weights")["weights"])
    paths = {"oe": align(q.rotations[:n], ref.rotations).path,
             "wooe": align(q.rotations[:n], ref.rotations, w, path_weighting=True).path,
             "dtw": align(q.rotations[:n], ref.rotations, open_end=False).path}
    fig.example_alignment(local_cost(q.rotations[:n], ref.rotations), paths,
                          f"{q.id} against reference {ref.id}", out / "fig3_example.png",
                          out / "fig3_example.csv")
    pngs.append(out / "fig3_example.png")
    return pngs


class log_to:
    """Route stderr (progress lines, warnings) to a rule's log file while a stage runs.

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
        return self

    def __exit__(self, kind, exc, tb):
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


def run_in_memory(ds: Dataset, n_folds: int = 5, seed: int = 1,
                  cma: Mapping | None = None, fractions: Sequence[float] | None = None,
                  diagonal_weight: float = 2.0, reference: str = "medoid",
                  ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The whole protocol for one data set without files: (scores, summary).

    The same steps as the workflow (folds, medoid reference, variance and CMA-ES weights,
    the six methods) for a quick study from Python or a test.
    """
    fractions = list(fractions or scoring.FRACTIONS)
    cfg = dict(cma or {})
    cfg.setdefault("fractions", fractions)
    cfg = weights_mod.CMAConfig.from_dict(cfg)
    folds = folds_mod.make_folds(ds, n_folds, seed)
    tables = []
    for fold in range(n_folds):
        train = scoring.training_ids(folds, fold)
        rid, _ = scoring.choose_reference(ds, train, reference)
        ref = ds[rid]
        recs = [ds[r] for r in train]
        pairs = [(r.rotations, ref.rotations, r.segments, ref.segments)
                 for r in recs if r.id != rid]
        w = {"variance": weights_mod.variance_weights(recs),
             "cma": weights_mod.optimise_weights(pairs, cfg, path_weighting=True,
                                                 progress=lambda m: None).weights}
        tables.append(scoring.score_fold(ds, folds, fold, rid, w, fractions=fractions,
                                 diagonal_weight=diagonal_weight))
    scores = pd.concat(tables, ignore_index=True)
    return scores, scoring.aggregate(scores)


def compare_runs(run_a, run_b, actions: Sequence[str], labels: Sequence[str] = ("a", "b"),
                 out=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Two finished runs of the same protocol side by side (e.g. two reference choices):
    per action and method the quality in each (mean over recordings, then over fractions),
    and the paired
    Wilcoxon test per recording (`scoring.paired_tests`, run b minus run a); and per fold
    the length of each run's reference against the training median. Written to
    `out`/comparison.csv and `out`/references.csv when `out` is given."""
    a_lab, b_lab = labels
    rows, refs = [], []
    for action in actions:
        sa, sb = (pd.read_csv(Results(r).scores(action)) for r in (run_a, run_b))
        both = pd.concat([sa.assign(method=sa.method + f" ({a_lab})"),
                          sb.assign(method=sb.method + f" ({b_lab})")], ignore_index=True)
        methods = [m for m in sa.method.unique() if m in set(sb.method)]
        tests = scoring.paired_tests(both, [(f"{m} ({b_lab})", f"{m} ({a_lab})") for m in methods])
        for m, t in zip(methods, tests.itertuples(), strict=True):
            rows.append({"action": action, "method": m,
                         f"quality_{a_lab}": sa[sa.method == m].groupby("fraction").quality
                         .mean().mean(),
                         f"quality_{b_lab}": sb[sb.method == m].groupby("fraction").quality
                         .mean().mean(),
                         "paired_diff": t.mean_diff, "p_value": t.p_value,
                         "rank_biserial": t.rank_biserial, "n": t.n})
        ds = load(Results(run_a).dataset(action))
        lengths = {r.id: r.n_frames for r in ds}
        folds = read_folds(Results(run_a).folds(action), ds)
        for k in sorted(folds.fold.unique()):
            ra, rb = (read_reference(Results(r).reference(action, k), ds)
                      for r in (run_a, run_b))
            train = folds[folds.fold != k].recording
            refs.append({"action": action, "fold": int(k), f"reference_{a_lab}": ra,
                         f"frames_{a_lab}": lengths[ra], f"reference_{b_lab}": rb,
                         f"frames_{b_lab}": lengths[rb],
                         "training_median_frames": float(np.median([lengths[r] for r in
                                                                    train]))})
    comparison, references = pd.DataFrame(rows), pd.DataFrame(refs)
    if out is not None:
        atomic_write_csv(Path(out) / "comparison.csv", comparison)
        atomic_write_csv(Path(out) / "references.csv", references)
    return comparison, references


def band_tempo(dataset, folds, references: Sequence, cma: Sequence, cma_plain: Sequence,
               out, png, figure_csv, band: Mapping | None = None,
               factors: Sequence[float] | None = None,
               fractions: Sequence[float] | None = None) -> pd.DataFrame:
    """The online band on inputs at other tempos (`tempo.tempo_scores`), every fold: the
    scores into `out`, the figure (quality by tempo, with and without band) into `png`
    with its numbers in `figure_csv`."""
    from . import plots as fig  # matplotlib: loaded when a figure is drawn

    ds = load(dataset)
    table = read_folds(folds, ds)
    parts = []
    for k, (ref, w, wp) in enumerate(zip(references, cma, cma_plain, strict=True)):
        say(f"band tempo: fold {k + 1}/{len(cma)}")
        weights = {"cma": read_weights_values(w, ds), "cma-plain": read_weights_values(wp, ds)}
        parts.append(tempo.tempo_scores(ds, table, k, read_reference(ref, ds),
                                  weights, band, factors or tempo.FACTORS, fractions=fractions))
    scores = pd.concat(parts, ignore_index=True)
    atomic_write_csv(out, scores)
    fig.band_tempo(scores, png, figure_csv)
    return scores
