"""The counting study: repetitions counted by `RepetitionCounter` in camera-pose videos
whose every repetition is marked (RepCount-A, docs/camera-pose.md).

Per video the count and every repetition's interval, by two template protocols:

- ``other videos``: an action's templates are the first annotated repetitions of that
  action's videos in the *other* fold of the annotation table's ``fold`` column, the
  `CountingConfig.templates_per_action` most central of them (least median DTW cost to
  the others); the whole video is counted. With the true action (its templates only) and
  with the action predicted (every action's templates loaded at once, the best-fitting
  chain's count).
- ``own first``: the video's own first annotated repetition is the template and the rest
  is counted (predicted count = 1 + counted).
- ``own period``: no repetition of the video marked and no one else's template: the
  video's own period (`live.counter.period_template`, searched between 0.4 and 2.5 times
  the median first-repetition length of the action's videos in the other fold) gives the
  template, and the whole video is counted (true action).

The filler cost (`CounterConfig.filler`) is chosen from `CountingConfig.filler_grid` on
the other fold only, by least MAE (``other videos``: each video of the template fold
counted with the templates of that fold's other videos; ``own first``: the other fold's
videos by their own first repetition). A baseline counts peaks of the first principal
component of the landmark channels (at least half the action's typical template length
apart, prominence a quarter of the component's range) in the same run.

Every protocol runs with the counter's rejection as configured (`CounterConfig`:
``max_cost``, ``max_travel``, ``min_repeats``; column ``rejection`` "on") and, where that
rejects anything, without it ("off", `CounterConfig.without_rejection`). ``own first``
counts the stream after the template's own repetition, which is the pattern's first
repeat: there the counter's ``min_repeats`` is one less. Two measurements of movement
the counter was not shown:

- **no repetition** (`no_repetition`): each video's stretches before its first and after
  its last annotated repetition, each counted as a stream of its own with the video's
  first repetition as template (the ``own first`` filler of its fold), where at least as
  long as that template; all should count 0.
- **leave one action out** (`leave_one_action_out`): each video counted with the
  templates of every other action (as ``other videos`` picks them, from the other fold),
  none of its own action, at the counter's own filler; all should count 0 and name the
  action ``"none"``.

Figures as the field defines them: MAE = mean |predicted - true| / true, OBO = share of
videos with |predicted - true| <= 1; a video with a true count of 0 would be scored by
|predicted| alone in MAE (denominator 1; RepCount-A's test videos have none); detection
F1 of repetition intervals matched one to one at IoU >= 0.5.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import atomic_write, atomic_write_csv
from ..data.landmarks import LandmarkOptions
from ..data.readers import reader
from ..data.readers.base import ReadOptions
from ..dtw import align
from ..live.counter import (
    NO_ACTION,
    CounterConfig,
    RepetitionCounter,
    cycle_template,
    period_template,
)
from ..settings import Settings

PROTOCOLS = ("other videos", "own first", "own period")
#: `own period`: the period searched between these multiples of the action's typical
#: first-repetition length in the other fold (fixed before measuring)
PERIOD_RANGE = (0.4, 2.5)


@dataclass(frozen=True)
class CountingConfig(Settings):
    """The counting study's settings (config section ``counting``).

    Attributes
    ----------
    frame_rate : float
        The videos' frame rate where the files do not say (RepCount-A: about 24-30).
    templates_per_action : int
        Protocol ``other videos``: templates per action (0: every video of the other fold).
    filler_grid : tuple of float
        The filler costs tried on the other fold.
    iou : float
        Least intersection over union of a detected and a true repetition to match.
    """

    section = "counting"
    frame_rate: float = 30.0
    templates_per_action: int = 3
    filler_grid: tuple[float, ...] = (1.5, 2.0, 2.5, 3.0, 4.0)
    iou: float = 0.5

    def check(self) -> None:
        if not 0 < self.frame_rate <= 1000:
            raise ValueError(f"frame_rate: must be in (0, 1000], got {self.frame_rate}")
        if not 0 <= self.templates_per_action <= 100:
            raise ValueError("templates_per_action: a whole number from 0 to 100, got "
                             f"{self.templates_per_action}")
        if not self.filler_grid or not all(0 < g <= 1000 for g in self.filler_grid):
            raise ValueError(f"filler_grid: numbers in (0, 1000], got {self.filler_grid}")
        if not 0 < self.iou <= 1:
            raise ValueError(f"iou: must be in (0, 1], got {self.iou}")


@dataclass
class Video:
    """One annotated video: its frames (T, C, 4), action, fold and true repetitions."""

    id: str
    action: str
    fold: int
    frames: np.ndarray
    channels: tuple
    frame_rate: float
    cycles: list = field(default_factory=list)


def _frames_list(cell) -> list[int]:
    return [int(float(x)) for x in str(cell).split()] if isinstance(cell, str) else []


def read_videos(landmarks, annotations, cfg: CountingConfig, options: Mapping | None = None,
                progress: Callable[[str], None] = print) -> list[Video]:
    """The annotated videos: landmarks by the ``landmarks`` reader (`options` its own
    settings), repetitions from a table with columns video, action, fold (or
    test_cv_fold), cycle_starts and cycle_ends (frames separated by spaces, inclusive)."""
    table = pd.read_csv(annotations)
    if "fold" not in table and "test_cv_fold" in table:
        table = table.rename(columns={"test_cv_fold": "fold"})
    missing = {"video", "action", "fold", "cycle_starts", "cycle_ends"} - set(table)
    if missing:
        raise ValueError(f"{annotations}: no column {sorted(missing)[0]!r}")
    table = table[table.fold.notna()]
    table = table.assign(key=table.video.astype(str).str.rsplit(".", n=1).str[0])
    rows = table.set_index("key")
    opts = ReadOptions(frame_rate=cfg.frame_rate)
    lm = LandmarkOptions.from_dict(dict(options or {}), "counting.options")
    out = []
    for take in reader("landmarks").takes(landmarks, opts, own=lm):
        key = take.id.split("/")[-1]
        if key not in rows.index:
            continue
        r = rows.loc[key]
        starts, ends = _frames_list(r.cycle_starts), _frames_list(r.cycle_ends)
        if len(starts) != len(ends):
            raise ValueError(f"{annotations}: video {r.video}: {len(starts)} starts, "
                             f"{len(ends)} ends")
        out.append(Video(key, str(r.action), int(r.fold), take.frames, take.channels,
                         take.frame_rate, list(zip(starts, ends, strict=True))))
    progress(f"counting: {len(out)} annotated videos of {len(rows)} in the table")
    if not out:
        raise ValueError(f"{landmarks}: no video of {annotations}")
    return out


def first_template(v: Video):
    """The template of a video's first annotated repetition."""
    a, b = v.cycles[0]
    return cycle_template(v.frames[a:b + 1], v.action, v.channels, v.frame_rate,
                          f"{v.id}:{a}-{b}")


def central(templates: Sequence, n: int) -> list:
    """The `n` templates of least median DTW cost (per path step) to the others (all for
    0 or fewer than n + 1)."""
    if n <= 0 or len(templates) <= n:
        return list(templates)
    k = len(templates)
    cost = np.zeros((k, k))
    for i in range(k):
        for j in range(i + 1, k):
            a = align(templates[i].reference, templates[j].reference, open_end=False,
                      path_weighting=True)
            cost[i, j] = cost[j, i] = a.cost / a.length
    med = [np.median(np.delete(cost[i], i)) for i in range(k)]
    return [templates[i] for i in np.argsort(med, kind="stable")[:n]]


def count(frames: np.ndarray, templates: Sequence, config: CounterConfig):
    """(result, microseconds per frame) of a counter over `frames`."""
    counter = RepetitionCounter(templates, config)
    t0 = time.perf_counter()
    for f in frames:
        counter.push(f)
    us = (time.perf_counter() - t0) / max(1, len(frames)) * 1e6
    return counter.finish(), us


def iou(a, b) -> float:
    inter = max(0, min(a[1], b[1]) - max(a[0], b[0]) + 1)
    return inter / ((a[1] - a[0] + 1) + (b[1] - b[0] + 1) - inter)


def matched(pred, true, least: float = 0.5) -> int:
    """Predicted intervals matched one to one to true ones at IoU >= `least`."""
    used, hits = set(), 0
    for p in pred:
        best = max(((iou(p, t), k) for k, t in enumerate(true) if k not in used),
                   default=(0.0, -1))
        if best[0] >= least:
            used.add(best[1])
            hits += 1
    return hits


def _row(v: Video, protocol: str, given: str, pred_action: str, n: int, intervals,
         true_cycles, us: float, filler: float, least: float) -> dict:
    return {"video": v.id, "action": v.action, "fold": v.fold, "protocol": protocol,
            "action_given": given, "predicted_action": pred_action, "true": len(v.cycles),
            "predicted": n, "matched": matched(intervals, true_cycles, least),
            "n_intervals": len(intervals), "n_true_intervals": len(true_cycles),
            "us_per_frame": us, "filler": filler}


def _mae(rows: Sequence[dict]) -> float:
    return float(np.mean([abs(r["predicted"] - r["true"]) / max(r["true"], 1)
                          for r in rows]))


def own_first(videos: Sequence[Video], cfg: CountingConfig, counter: CounterConfig,
              progress=print, firsts: Mapping | None = None) -> list[dict]:
    """Protocol ``own first``, the filler chosen on the other fold (`firsts`: each
    video's `first_template` by id, made here where not given)."""
    usable = [v for v in videos if len(v.cycles) >= 2]
    firsts = firsts or _firsts(usable)
    # the template's own repetition, just before the stream, is the pattern's first repeat
    counter = replace(counter, min_repeats=max(1, counter.min_repeats - 1))
    runs = {}
    for g in cfg.filler_grid:
        c = replace(counter, filler=g)
        for v in usable:
            b = v.cycles[0][1]
            res, us = count(v.frames[b + 1:], [firsts[v.id]], c)
            shifted = [(s + b + 1, e + b + 1) for s, e in res.intervals[v.action]]
            runs[g, v.id] = _row(v, "own first", "true", v.action, 1 + res.count,
                                 [v.cycles[0], *shifted], v.cycles, us, g, cfg.iou)
        progress(f"counting: own first, filler {g}: MAE "
                 f"{_mae([runs[g, v.id] for v in usable]):.3f}")
    rows = []
    for fold in sorted({v.fold for v in usable}):
        other = [v for v in usable if v.fold != fold]
        g = min(cfg.filler_grid, key=lambda g: _mae([runs[g, v.id] for v in other]))
        rows += [runs[g, v.id] for v in usable if v.fold == fold]
    return rows


def _firsts(videos: Sequence[Video]) -> dict:
    return {v.id: first_template(v) for v in videos if v.cycles}


def _templates_of(videos: Sequence[Video], n: int, firsts: Mapping) -> dict[str, list]:
    """Per action the `n` most central of the videos' first repetitions."""
    by_action = {}
    for v in videos:
        if v.cycles:
            by_action.setdefault(v.action, []).append(firsts[v.id])
    return {a: central(ts, n) for a, ts in by_action.items()}


def other_videos(videos: Sequence[Video], cfg: CountingConfig, counter: CounterConfig,
                 progress=print, firsts: Mapping | None = None) -> list[dict]:
    """Protocol ``other videos`` with the true and with the predicted action; the filler
    chosen by counting each video of the template fold with its fold's other videos'
    templates (`firsts` as for `own_first`)."""
    firsts = firsts or _firsts(videos)
    n = cfg.templates_per_action
    folds = sorted({v.fold for v in videos})
    rows = []
    for fold in folds:
        train = [v for v in videos if v.fold != fold]
        test = [v for v in videos if v.fold == fold]
        # each training video's templates from its fold's other videos, for every filler
        held_out = {v.id: _templates_of([u for u in train if u is not v and u.action == v.action],
                                        n, firsts).get(v.action) for v in train}
        scores = {}
        for g in cfg.filler_grid:
            c = replace(counter, filler=g)
            runs = []
            for v in train:
                if held_out[v.id] is None:
                    continue
                res, _ = count(v.frames, held_out[v.id], c)
                runs.append({"predicted": res.count, "true": len(v.cycles)})
            scores[g] = _mae(runs)
        g = min(cfg.filler_grid, key=scores.get)
        progress(f"counting: other videos, fold {fold}: filler {g} (MAE on fold "
                 f"{'+'.join(str(f) for f in folds if f != fold)}: "
                 + ", ".join(f"{k} {s:.3f}" for k, s in scores.items()) + ")")
        c = replace(counter, filler=g)
        templates = _templates_of(train, n, firsts)
        everything = [t for ts in templates.values() for t in ts]
        for v in test:
            if v.action in templates:
                res, us = count(v.frames, templates[v.action], c)
                rows.append(_row(v, "other videos", "true", v.action, res.count,
                                 res.intervals[v.action], v.cycles, us, g, cfg.iou))
            res, us = count(v.frames, everything, c)
            rows.append(_row(v, "other videos", "predicted", res.action, res.count,
                             res.intervals.get(res.action, []), v.cycles, us, g, cfg.iou))
    return rows


def own_period(videos: Sequence[Video], cfg: CountingConfig, counter: CounterConfig,
               progress=print) -> list[dict]:
    """Protocol ``own period``, the filler chosen on the other fold's videos (by the same
    protocol)."""
    runs = {}
    for v in videos:
        other = [u for u in videos if u.fold != v.fold and u.action == v.action and u.cycles]
        if not other:
            continue
        typical = float(np.median([u.cycles[0][1] - u.cycles[0][0] + 1 for u in other]))
        t = period_template(v.frames, v.action, v.channels, v.frame_rate,
                            int(PERIOD_RANGE[0] * typical), int(PERIOD_RANGE[1] * typical),
                            f"{v.id}:period")
        for g in cfg.filler_grid:
            if t is None:
                res, us, reps = None, float("nan"), []
            else:
                res, us = count(v.frames, [t], replace(counter, filler=g))
                reps = res.intervals[v.action]
            runs[g, v.id] = _row(v, "own period", "true", v.action, len(reps), reps,
                                 v.cycles, us, g, cfg.iou)
    rows = []
    for fold in sorted({v.fold for v in videos}):
        other = [v for v in videos if v.fold != fold and (cfg.filler_grid[0], v.id) in runs]
        g = min(cfg.filler_grid, key=lambda g: _mae([runs[g, v.id] for v in other]))
        progress(f"counting: own period, fold {fold}: filler {g}")
        rows += [runs[g, v.id] for v in videos if v.fold == fold and (g, v.id) in runs]
    return rows


def pc_peaks(videos: Sequence[Video], cfg: CountingConfig) -> list[dict]:
    """The baseline: peaks of the first principal component of each video's channels."""
    from scipy.signal import find_peaks
    from sklearn.decomposition import PCA

    rows = []
    for v in videos:
        other = [u for u in videos if u.fold != v.fold and u.action == v.action and u.cycles]
        length = np.median([u.cycles[0][1] - u.cycles[0][0] + 1 for u in other]) \
            if other else v.frame_rate
        x = pd.DataFrame(v.frames[..., 1:].reshape(len(v.frames), -1)).ffill().bfill()
        x = x.fillna(0.0).to_numpy()
        pc = PCA(1).fit_transform(x)[:, 0] if np.ptp(x, axis=0).max() > 0 \
            else np.zeros(len(x))
        prom = 0.25 * max(np.ptp(pc), 1e-12)
        peaks, _ = find_peaks(pc, distance=max(1, int(0.5 * length)), prominence=prom)
        troughs, _ = find_peaks(-pc, distance=max(1, int(0.5 * length)), prominence=prom)
        n = max(len(peaks), len(troughs))
        rows.append(_row(v, "PC1 peaks", "true", v.action, n, [], v.cycles, float("nan"),
                         float("nan"), cfg.iou))
    return rows


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """MAE, OBO, F1, action accuracy and time per protocol, action given, rejection and
    action (and 'all')."""
    t = rows.assign(err=rows.predicted - rows.true)
    t = t.assign(ae=t.err.abs() / t.true.clip(lower=1), obo=t.err.abs() <= 1,
                 right_action=t.predicted_action == t.action)
    out = []
    for (p, g, rej), part in t.groupby(["protocol", "action_given", "rejection"],
                                       sort=False):
        for action, sub in [*part.groupby("action"), ("all", part)]:
            denom = sub.n_intervals.sum() + sub.n_true_intervals.sum()
            has = sub.n_intervals.sum() > 0
            out.append({"protocol": p, "action_given": g, "rejection": rej, "action": action,
                        "videos": len(sub), "MAE": sub.ae.mean(), "OBO": sub.obo.mean(),
                        "F1": 2 * sub.matched.sum() / denom if has else np.nan,
                        "bias": sub.err.mean(), "action_accuracy": sub.right_action.mean(),
                        "us_per_frame": sub.us_per_frame.median()})
    return pd.DataFrame(out)


def _variants(counter: CounterConfig) -> list[tuple[str, CounterConfig]]:
    """(rejection, settings): as configured, and without rejection where that differs."""
    off = counter.without_rejection()
    return [("on", counter), ("off", off)] if off != counter else [("off", counter)]


def run(videos: Sequence[Video], cfg: CountingConfig, counter: CounterConfig | None = None,
        progress=print) -> pd.DataFrame:
    """Every protocol's rows (one per video, protocol and rejection)."""
    counter = counter or CounterConfig()
    firsts = _firsts(videos)
    parts = {}
    for label, c in _variants(counter):
        progress(f"counting: rejection {label}")
        parts["own first", label] = own_first(videos, cfg, c, progress, firsts)
        parts["other videos", label] = other_videos(videos, cfg, c, progress, firsts)
        parts["own period", label] = own_period(videos, cfg, c, progress)
    rows = [{**r, "rejection": label} for p in ("own first", "other videos", "own period")
            for (q, label), part in parts.items() if q == p for r in part]
    rows += [{**r, "rejection": "-"} for r in pc_peaks(videos, cfg)]
    return pd.DataFrame(rows)


def no_repetition(videos: Sequence[Video], fillers: Mapping, counter: CounterConfig,
                  firsts: Mapping | None = None) -> pd.DataFrame:
    """Per stretch with no repetition (before the first and after the last annotated
    one, at least as long as the video's first repetition, its template) the count,
    with the filler `fillers` gives the video (its ``own first`` filler)."""
    firsts = firsts or _firsts(videos)
    rows = []
    for v in videos:
        if v.id not in fillers or v.id not in firsts:
            continue
        t = firsts[v.id]
        for part, frames in (("before", v.frames[:v.cycles[0][0]]),
                             ("after", v.frames[v.cycles[-1][1] + 1:])):
            if len(frames) >= t.n_frames:
                res, us = count(frames, [t], replace(counter, filler=fillers[v.id]))
                rows.append({"video": v.id, "action": v.action, "part": part,
                             "frames": len(frames), "template_frames": t.n_frames,
                             "count": res.count, "us_per_frame": us})
    return pd.DataFrame(rows, columns=["video", "action", "part", "frames",
                                       "template_frames", "count", "us_per_frame"])


def leave_one_action_out(videos: Sequence[Video], cfg: CountingConfig,
                         counter: CounterConfig, firsts: Mapping | None = None
                         ) -> pd.DataFrame:
    """Per video its count with the templates of every action but its own (the
    `CountingConfig.templates_per_action` most central first repetitions of each in the
    other fold), at the counter's own filler: nothing of the video's action enters."""
    firsts = firsts or _firsts(videos)
    rows = []
    for fold in sorted({v.fold for v in videos}):
        train = [v for v in videos if v.fold != fold]
        for v in videos:
            if v.fold != fold:
                continue
            templates = _templates_of([u for u in train if u.action != v.action],
                                      cfg.templates_per_action, firsts)
            res, us = count(v.frames, [t for ts in templates.values() for t in ts], counter)
            rows.append({"video": v.id, "action": v.action, "fold": v.fold,
                         "predicted_action": res.action, "true": len(v.cycles),
                         "predicted": res.count, "us_per_frame": us})
    return pd.DataFrame(rows)


def _with_all(table: pd.DataFrame, by: str) -> list:
    """((rejection, key), rows) per rejection and `by`, then per rejection with key 'all'."""
    return [*table.groupby(["rejection", by], sort=False),
            *(((label, "all"), sub) for label, sub in table.groupby("rejection", sort=False))]


def unseen_summary(stretches: pd.DataFrame, unseen: pd.DataFrame) -> tuple[pd.DataFrame,
                                                                          pd.DataFrame]:
    """no_repetition.csv (per rejection and part: stretches, share counted 0, mean
    count) and leave_one_action_out.csv (per rejection and left-out action: counted per
    true repetition, share named "none")."""
    a = []
    for (label, part), sub in _with_all(stretches, "part"):
        a.append({"rejection": label, "part": part, "stretches": len(sub),
                  "videos": sub.video.nunique(), "counted_0": (sub["count"] == 0).mean(),
                  "mean_count": sub["count"].mean(), "frames": sub.frames.sum(),
                  "us_per_frame": sub.us_per_frame.median()})
    b = []
    for (label, action), sub in _with_all(unseen, "action"):
        b.append({"rejection": label, "action": action, "videos": len(sub),
                  "true": sub.true.sum(), "counted": sub.predicted.sum(),
                  "per_true_repetition": sub.predicted.sum() / max(1, sub.true.sum()),
                  "named_none": (sub.predicted_action == NO_ACTION).mean(),
                  "us_per_frame": sub.us_per_frame.median()})
    return pd.DataFrame(a), pd.DataFrame(b)


def figure(table: pd.DataFrame, path: Path) -> None:
    """MAE per action and protocol (the summary's numbers; with the rejection as
    configured), a seaborn bar chart."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import seaborn as sns

    if (table.rejection == "on").any():
        table = table[table.rejection != "off"]
    t = table.assign(method=table.protocol + " (" + table.action_given + " action)")
    fig, ax = plt.subplots(figsize=(10, 4.5))
    sns.barplot(t, x="action", y="MAE", hue="method", ax=ax)
    ax.set_ylabel("MAE  |predicted - true| / true")
    ax.set_xlabel("")
    ax.tick_params(axis="x", rotation=30)
    ax.set_title("RepCount-A camera pose: counting error per action")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def checked(cfg: Mapping) -> tuple[CountingConfig, CounterConfig, dict]:
    """The ``counting`` section built once (a bad value named by its key path)."""
    where = "counting"
    for key in ("landmarks", "annotations"):
        if not cfg.get(key):
            raise ValueError(f"{where}.{key}: a path is needed")
    own = {f.name for f in fields(CountingConfig)}  # the section's keys that are the study's
    study = {k: v for k, v in cfg.items() if k in own}
    c = CountingConfig.from_dict(study, where)
    counter = CounterConfig.from_dict(cfg.get("counter"), f"{where}.counter")
    options = dict(cfg.get("options") or {})
    LandmarkOptions.from_dict(options, f"{where}.options")
    return c, counter, options


def study_of_config(cfg: Mapping, out, progress=print) -> dict[str, pd.DataFrame]:
    """The study of a ``counting`` config section: counts.csv (per video, protocol and
    rejection), summary.csv (per protocol, rejection and action), headline.csv,
    figures/counting.png (with its CSV), and the movement not shown: stretches.csv and
    no_repetition.csv (`no_repetition`), unseen_actions.csv and leave_one_action_out.csv
    (`leave_one_action_out`) in `out`."""
    c, counter, options = checked(cfg)
    videos = read_videos(cfg["landmarks"], cfg["annotations"], c, options, progress)
    rows = run(videos, c, counter, progress)
    table = summary(rows)
    stretches, unseen = [], []
    firsts = _firsts(videos)
    for label, settings in _variants(counter):
        own = rows[(rows.protocol == "own first") & (rows.rejection == label)]
        fillers = dict(zip(own.video, own.filler, strict=True))
        stretches.append(no_repetition(videos, fillers, settings, firsts)
                         .assign(rejection=label))
        unseen.append(leave_one_action_out(videos, c, settings, firsts).assign(rejection=label))
    stretches, unseen = pd.concat(stretches), pd.concat(unseen)
    quiet, left_out = unseen_summary(stretches, unseen)
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    atomic_write_csv(out / "counts.csv", rows)
    atomic_write_csv(out / "stretches.csv", stretches.round(4))
    atomic_write_csv(out / "unseen_actions.csv", unseen.round(4))
    atomic_write_csv(out / "no_repetition.csv", quiet.round(4))
    atomic_write_csv(out / "leave_one_action_out.csv", left_out.round(4))
    atomic_write_csv(out / "summary.csv", table.round(4))
    head = table[table.action == "all"].drop(columns="action").round(3)
    atomic_write_csv(out / "headline.csv", head)
    shown = table[table.action != "all"]
    atomic_write_csv(out / "figures" / "counting.csv", shown.round(4))
    atomic_write(out / "figures" / "counting.png", lambda p: figure(shown, p), ".png")
    for _, r in head.iterrows():
        progress(f"counting: {r.protocol} ({r.action_given} action, rejection "
                 f"{r.rejection}): MAE {r.MAE:.3f}, OBO {r.OBO:.3f}, F1 {r.F1:.3f}, action "
                 f"{r.action_accuracy:.3f}")
    for _, r in quiet[quiet.part == "all"].iterrows():
        progress(f"counting: no repetition (rejection {r.rejection}): {r.counted_0:.3f} of "
                 f"{r.stretches} stretches counted 0, mean count {r.mean_count:.2f}")
    for _, r in left_out[left_out.action == "all"].iterrows():
        progress(f"counting: leave one action out (rejection {r.rejection}): "
                 f"{r.per_true_repetition:.3f} counted per true repetition, "
                 f"{r.named_none:.3f} named none")
    return {"counts": rows, "summary": table, "headline": head, "no_repetition": quiet,
            "leave_one_action_out": left_out, "stretches": stretches, "unseen": unseen}
