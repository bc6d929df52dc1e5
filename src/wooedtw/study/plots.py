"""The study's figures: seaborn PNGs, each written next to the CSV of the numbers behind it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from ..data.files import atomic_write, atomic_write_csv  # noqa: E402

#: The paper's comparisons: figure name -> (methods, title).
COMPARISONS = {
    "fig2_dtw_vs_oe": (("dtw", "oe"), "Offline DTW vs Open-End DTW"),
    "fig4_oe_variants": (("oe", "oe-plw", "oe-diagonal"),
                         "OE-DTW, with path-length weighting, with diagonal penalty"),
    "fig5_weights": (("oe-plw", "oe-plw-variance", "wooe"),
                     "Path-length weighting: uniform, variance and optimised weights"),
}


def _save(fig, png: Path) -> None:
    try:
        atomic_write(png, lambda tmp: fig.savefig(tmp, dpi=130, bbox_inches="tight"),
                     suffix=".png")
    finally:
        plt.close(fig)


def quality_curves(scores: pd.DataFrame, methods: Sequence[str], title: str, png,
                   csv) -> pd.DataFrame:
    """Quality vs fraction observed: mean over folds with a band of +- one std over folds.
    Offline DTW, scored on the complete input only, is drawn as a horizontal line."""
    sns.set_theme(style="whitegrid")
    fold_means = (scores[scores.method.isin(methods)]
                  .groupby(["method", "fraction", "fold"], as_index=False)["quality"].mean())
    table = (fold_means.groupby(["method", "fraction"])["quality"]
             .agg(["mean", "std", "count"]).reset_index())
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    palette = dict(zip(methods, sns.color_palette("colorblind", len(methods)), strict=True))
    for m in methods:
        t = table[table.method == m]
        if t.empty:
            continue
        std = t["std"].fillna(0).to_numpy()
        if len(t) == 1:  # complete input only
            ax.axhline(t["mean"].iloc[0], color=palette[m], ls="--", label=f"{m} (complete)")
            continue
        ax.plot(t.fraction, t["mean"], marker="o", ms=3, color=palette[m], label=m)
        ax.fill_between(t.fraction, np.clip(t["mean"] - std, 0, 1),  # quality is in [0, 1]
                        np.clip(t["mean"] + std, 0, 1), color=palette[m], alpha=0.2)
    ax.set(xlabel="fraction of the input observed", ylabel="alignment quality",
           title=title, ylim=(0, 1.02), xlim=(0, 1.02))
    ax.legend(loc="lower right", fontsize=8)
    _save(fig, Path(png))
    atomic_write_csv(csv, table.rename(columns={"count": "n_folds"}))
    return table


def example_alignment(cost: np.ndarray, paths: dict[str, np.ndarray], title: str, png,
                      csv) -> None:
    """Cost matrix with the warping paths of several methods (the paper's Fig. 3)."""
    sns.set_theme(style="white")
    fig, ax = plt.subplots(figsize=(5.6, 5))
    im = ax.imshow(cost.T, origin="lower", aspect="auto", cmap="mako_r")
    fig.colorbar(im, ax=ax, label="local cost M")
    colors = sns.color_palette("bright", len(paths))
    rows = []
    for (name, path), color in zip(paths.items(), colors, strict=True):
        ax.plot(path[:, 0], path[:, 1], color=color, lw=1.6, label=name)
        rows += [(name, int(i), int(j)) for i, j in path]
    ax.set(xlabel="input frame", ylabel="reference frame", title=title)
    ax.legend(loc="upper left", fontsize=8)
    _save(fig, Path(png))
    atomic_write_csv(csv, pd.DataFrame(rows, columns=["method", "query_frame",
                                                      "reference_frame"]))


#: the weights' methods as the figures name them
WEIGHT_NAMES = {"cma": "CMA-ES (WOOE-DTW)", "variance": "variance rule"}


def joint_weights(table: pd.DataFrame, png, csv) -> None:
    """Weights per joint (rows: method, fold, joint, weight), CMA-ES and variance: mean
    over folds, and sd over folds clipped at 0 (a weight is never negative)."""
    sns.set_theme(style="whitegrid")
    joints = list(dict.fromkeys(table.joint))
    methods = [m for m in WEIGHT_NAMES if m in set(table.method)] + sorted(
        set(table.method) - set(WEIGHT_NAMES))
    stats = table.groupby(["method", "joint"])["weight"].agg(["mean", "std"]).fillna(0)
    fig, ax = plt.subplots(figsize=(8, 4))
    width = 0.8 / len(methods)
    x = np.arange(len(joints))
    for k, (m, colour) in enumerate(zip(methods, sns.color_palette(n_colors=len(methods)),
                                        strict=True)):
        s = stats.loc[m].reindex(joints)
        at = x - 0.4 + width * (k + 0.5)
        ax.bar(at, s["mean"], width, color=colour, label=WEIGHT_NAMES.get(m, m))
        ax.errorbar(at, s["mean"], yerr=[np.minimum(s["std"], s["mean"]), s["std"]],
                    fmt="none", ecolor="#333333", elinewidth=1.5)
    ax.set_xticks(x, joints, rotation=70)
    ax.set_xlim(-0.6, len(joints) - 0.4)
    top = float((stats["mean"] + stats["std"]).max())
    ax.set(title="Joint weights, each fold's vector divided by its mean (mean, sd over folds)",
           xlabel="joint", ylabel="relative weight", ylim=(0, 1.2 * top if top > 0 else 1))
    ax.legend(loc="upper center", ncol=len(methods))
    _save(fig, Path(png))
    atomic_write_csv(csv, table)


def convergence(history: pd.DataFrame, png, csv) -> None:
    """CMA-ES: best fitness so far per iteration and fold."""
    sns.set_theme(style="whitegrid")
    fig, ax = plt.subplots(figsize=(6.4, 4))
    sns.lineplot(data=history, x="iteration", y="best_so_far", hue="fold",
                 palette="colorblind", ax=ax)
    ax.set(ylabel="summed alignment error (training)", title="CMA-ES convergence")
    _save(fig, Path(png))
    atomic_write_csv(csv, history)


def latency(table: pd.DataFrame, png, csv) -> None:
    """Update and backtrace time vs fraction observed, and update time vs reference length."""
    sns.set_theme(style="whitegrid")
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    ref_len = table.loc[table.measure == "backtrace", "reference_length"].iloc[0]
    at = table[table.reference_length == ref_len]
    sns.barplot(data=at, x="fraction", y="median_us", hue="measure", ax=a)
    a.set(xlabel="fraction of the input observed", ylabel="median time (us)",
          title=f"per frame, reference of {ref_len} frames",
          ylim=(0, 1.3 * float(at.median_us.max())))  # room for the legend above the bars
    a.legend(loc="upper center", ncol=2, title=None)
    upd = table[(table.measure == "update") & (table.fraction == 1.0)]
    sns.lineplot(data=upd, x="reference_length", y="median_us", marker="o", ax=b)
    b.set(xlabel="reference frames", ylabel="median update time (us)",
          title="update vs reference length")
    _save(fig, Path(png))
    atomic_write_csv(csv, table)


def ablation_grid(scores: pd.DataFrame, grid: dict, png, csv) -> pd.DataFrame:
    """Quality of every (recursion, weights) cell of the ablation grid: averaged over the
    fractions, and at 20 / 60 / 100 % observed; mean and std over folds."""
    rows = []
    for name, m in grid.items():
        t = scores[scores.method == name]
        if t.empty or m.complete_only:
            continue
        kind = "cma" if m.weights.startswith("cma") else m.weights
        for label, part in (("mean over fractions", t),
                            *((f"{f:.0%} observed", t[np.isclose(t.fraction, f)])
                              for f in (0.2, 0.6, 1.0))):
            if part.empty:  # a fraction this study did not score
                continue
            per_fold = part.groupby("fold")["quality"].mean()
            rows.append((label, m.recursion, kind, name, per_fold.mean(), per_fold.std(),
                         per_fold.size))
    table = pd.DataFrame(rows, columns=["panel", "recursion", "weights", "method", "mean",
                                        "std", "n_folds"])
    sns.set_theme(style="white")
    panels = list(dict.fromkeys(table.panel))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8))
    for ax, panel in zip(np.atleast_1d(axes), panels, strict=True):
        t = table[table.panel == panel]
        mean = t.pivot(index="recursion", columns="weights", values="mean")
        std = t.pivot(index="recursion", columns="weights", values="std")
        order_r = [r for r in ("plain", "diagonal", "plw", "plw-nm", "sym2") if r in mean.index]
        order_w = [w for w in ("uniform", "variance", "cma") if w in mean.columns]
        mean, std = mean.loc[order_r, order_w], std.loc[order_r, order_w]
        labels = mean.map(lambda v: "" if np.isnan(v) else f"{v:.3f}") + std.map(
            lambda v: "" if np.isnan(v) else f"\n±{v:.3f}")
        sns.heatmap(mean, annot=labels, fmt="", cmap="crest", vmin=table["mean"].min(),
                    vmax=table["mean"].max(), cbar=False, ax=ax, annot_kws={"fontsize": 8})
        ax.set(title=panel, xlabel="joint weights", ylabel="recursion")
    fig.suptitle("Ablation: alignment quality (mean ± std over folds)")
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def extensions(scores: pd.DataFrame, methods: Sequence[str], png, csv) -> pd.DataFrame:
    """Mean quality over the fractions of the extensions next to `oe-cma` and `wooe`: mean
    and std over folds, and the share of the per-recording differences to `oe-cma` that
    are positive."""
    t = scores[scores.method.isin(methods) & ~np.isclose(scores.fraction, 0) &
               (scores.method != "dtw")]
    per_rec = t.groupby(["method", "recording"])["quality"].mean().unstack(0)
    rows = []
    for name in [m for m in methods if m in per_rec]:
        per_fold = t[t.method == name].groupby("fold")["quality"].mean()
        diff = (per_rec[name] - per_rec["oe-cma"]).dropna() if "oe-cma" in per_rec else None
        rows.append({"method": name, "mean": per_fold.mean(), "std": per_fold.std(),
                     "n_folds": per_fold.size,
                     "diff_vs_oe_cma": np.nan if diff is None else diff.mean(),
                     "share_better_than_oe_cma": np.nan if diff is None else
                     float((diff > 0).mean())})
    table = pd.DataFrame(rows)
    sns.set_theme(style="whitegrid")
    fig, ax = plt.subplots(figsize=(6.8, 0.32 * len(table) + 1.4))
    sns.barplot(data=table, y="method", x="mean", color="#4c72b0", ax=ax)
    ax.errorbar(table["mean"], np.arange(len(table)), xerr=table["std"], fmt="none",
                ecolor="black", capsize=2)
    for base, style in (("oe-cma", "--"), ("wooe", ":")):
        if base in set(table.method):
            ax.axvline(float(table.loc[table.method == base, "mean"].iloc[0]), color="grey",
                       linestyle=style, label=base)
    lo = max(0.0, float((table["mean"] - table["std"].fillna(0)).min()) - 0.05)
    ax.set(xlim=(lo, 1.0), xlabel="quality, mean over fractions (± std over folds)",
           ylabel="", title="The paper's future work against the best methods")
    ax.legend(loc="lower right", fontsize=8)
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def band_tempo(scores: pd.DataFrame, png, csv) -> pd.DataFrame:
    """Quality (mean over fractions, mean and std over folds) and, with a known time
    warp, the mean absolute end-frame error against the input's tempo, with and without
    the online band."""
    g = scores.groupby(["method", "tempo", "fold"])
    per_fold = g["quality"].mean().rename("quality").to_frame()
    has_truth = "end_error" in scores and scores["end_error"].notna().any()
    if has_truth:
        err = (100 * scores["end_error"].abs() / scores["reference_length"]).groupby(
            [scores.method, scores.tempo, scores.fold]).mean()
        per_fold["abs_end_error_pct"] = err
    table = per_fold.groupby(["method", "tempo"]).agg(["mean", "std"])
    table.columns = ["_".join(c) for c in table.columns]
    table = table.reset_index()
    sns.set_theme(style="whitegrid")
    panels = ["quality"] + (["abs_end_error_pct"] if has_truth else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 4.0))
    for ax, col in zip(np.atleast_1d(axes), panels, strict=True):
        sns.lineplot(data=per_fold.reset_index(), x="tempo", y=col, hue="method",
                     style="method", markers=True, errorbar="sd", ax=ax)
        ax.set_xscale("log", base=2)
        ax.set_xticks(sorted(scores.tempo.unique()))
        ax.set_xticklabels([f"{t:g}" for t in sorted(scores.tempo.unique())])
        ax.set(xlabel="input tempo (x the recorded one)",
               ylabel="quality, mean over fractions" if col == "quality" else
               "|end frame error| (% of reference)")
    fig.suptitle("The online band on faster and slower inputs (mean ± std over folds)",
                 y=1.02)
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def end_errors(scores: pd.DataFrame, methods: Sequence[str], png, csv) -> pd.DataFrame:
    """Error of the online estimate (matched reference frame of the newest input frame)
    against the generator's true time warp, in % of the reference, by fraction observed."""
    sns.set_theme(style="whitegrid")
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if "end_error" not in scores.columns or scores["end_error"].isna().all():
        table = pd.DataFrame(columns=["method", "fraction", "mean_abs_error_pct",
                                      "mean_error_pct", "n"])
        ax.text(0.5, 0.5, "no ground-truth time warp in this data set", ha="center",
                va="center", transform=ax.transAxes)
    else:
        t = scores[scores.method.isin(methods)].copy()
        t["error_pct"] = 100 * t["end_error"] / t["reference_length"]
        t["abs_error_pct"] = t["error_pct"].abs()
        table = (t.groupby(["method", "fraction"])
                 .agg(mean_abs_error_pct=("abs_error_pct", "mean"),
                      mean_error_pct=("error_pct", "mean"), n=("error_pct", "size"))
                 .reset_index())
        sns.lineplot(data=table, x="fraction", y="mean_abs_error_pct", hue="method",
                     marker="o", ax=ax)
    ax.set(xlabel="fraction of the input observed",
           ylabel="|estimated - true| end frame (% of reference)",
           title="Online estimate against the true time warp")
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def sample_recordings(ds, n: int, seed: int = 1) -> list:
    """`n` recordings spread over the subjects (one per subject, then a second, ...),
    chosen reproducibly from `seed`; the left-out ones are not in `ds`."""
    rng = np.random.default_rng(seed)
    by_subject = {s: [r for r in ds if r.subject == s] for s in ds.subjects}
    for recs in by_subject.values():
        rng.shuffle(recs)
    order = [s for s in rng.permutation(ds.subjects)]
    picked, depth = [], 0
    while len(picked) < min(n, len(ds)):
        for s in order:
            if depth < len(by_subject[s]) and len(picked) < n:
                picked.append(by_subject[s][depth])
        depth += 1
    return sorted(picked, key=lambda r: r.id)


def segment_signals(ds, png, csv, n: int = 12, seed: int = 1) -> pd.DataFrame:
    """For a sample of recordings: the segmenting signal over time, each segment shaded,
    so a person can see at a glance whether the labels describe the movement.

    Raises ValueError if the data set holds no segment signal (its segments came with the
    data, e.g. a BVH sidecar or the synthetic generator's timeline)."""
    recs = sample_recordings(ds, n, seed)
    if not recs or any(r.signal is None for r in recs):
        raise ValueError(f"{ds.action}: holds no segment signal (its segments came with the "
                         "data, not from a signal)")
    rows = []
    for r in recs:
        t = np.arange(r.n_frames) / r.frame_rate
        rows.append(pd.DataFrame({"recording": r.id, "subject": r.subject,
                                  "signal_label": r.signal_label, "frame": np.arange(r.n_frames),
                                  "time_s": t, "signal": r.signal,
                                  "segment": np.asarray(ds.segment_names)[r.segments]}))
    table = pd.concat(rows, ignore_index=True)
    sns.set_theme(style="whitegrid")
    cols = min(4, len(recs))
    nrows = -(-len(recs) // cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(3.4 * cols, 2.4 * nrows), squeeze=False)
    colours = sns.color_palette("colorblind", len(ds.segment_names))
    for ax, r in zip(axes.flat, recs, strict=False):
        t = np.arange(r.n_frames) / r.frame_rate
        bounds = np.flatnonzero(np.diff(r.segments)) + 1
        edges = np.concatenate([[0], bounds, [r.n_frames]])
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            ax.axvspan(t[a], t[b - 1] + 1 / r.frame_rate, color=colours[r.segments[a]],
                       alpha=0.35, lw=0)
        ax.plot(t, r.signal, color="black", lw=1.2)
        ax.set_title(f"{r.id}\n{r.signal_label}", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(recs):]:
        ax.set_axis_off()
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, alpha=0.35) for c in colours]
    fig.legend(handles, ds.segment_names, loc="lower center", ncol=len(colours),
               fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.02))
    fig.suptitle(f"{ds.action}: segments from {ds.signal or 'the segment signal'} "
                 f"(time in s)", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def session_timeline(session, action, segment, events, png, csv, ceiling=None,
                     final=None) -> pd.DataFrame:
    """A session's truth above, the monitor's live labels below (and the true-start
    ceiling's between, if given; and, if given, the labels as known once each repetition
    has ended at the bottom): one colour per action, shade per segment, grey idle; the
    reported repetitions as brackets."""
    names = list(session.actions)
    rows = {"frame": np.arange(session.n_frames), "time_s": np.arange(session.n_frames)
            / session.frame_rate, "truth_action": session.action,
            "truth_segment": session.segment, "live_action": action, "live_segment": segment}
    lanes = [("truth", session.action, session.segment)]
    if ceiling is not None:
        rows["ceiling_action"], rows["ceiling_segment"] = ceiling
        lanes.append(("true-start ceiling", *ceiling))
    lanes.append(("monitor, live", action, segment))
    if final is not None:
        rows["final_action"], rows["final_segment"] = final
        lanes.append(("monitor, after each repetition", *final))
    table = pd.DataFrame(rows)
    sns.set_theme(style="white")
    base = sns.color_palette("colorblind", len(names))
    fig, ax = plt.subplots(figsize=(13, 1.0 + 0.55 * len(lanes)))
    t = table.time_s.to_numpy()
    dt = 1 / session.frame_rate
    for y, (_, act, seg) in enumerate(reversed(lanes)):
        change = np.flatnonzero(np.diff(act * 100 + seg)) + 1
        for a, b in zip(np.concatenate([[0], change]), np.concatenate([change,
                                                                      [len(act)]]),
                        strict=True):
            if act[a] < 0:
                colour, alpha = (0.85, 0.85, 0.85), 1.0
            else:
                colour, alpha = base[act[a]], 0.35 + 0.13 * max(seg[a], 0)
            ax.broken_barh([(t[a], t[b - 1] - t[a] + dt)], (y - 0.4, 0.8),
                           facecolors=colour, alpha=min(alpha, 1.0), lw=0)
    for e in events:
        ax.plot([t[e.first], t[min(e.last, len(t) - 1)]], [-0.5, -0.5], color="black", lw=2)
    ax.set_yticks(range(len(lanes)), [n for n, *_ in reversed(lanes)])
    ax.set_xlabel("time (s)")
    ax.set_ylim(-0.8, len(lanes) - 0.5)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, alpha=0.7) for c in base] + [
        plt.Rectangle((0, 0), 1, 1, color=(0.85, 0.85, 0.85))]
    ax.legend(handles, names + ["idle"], ncol=len(names) + 1, loc="upper right",
              bbox_to_anchor=(1, 1.35), frameon=False, fontsize=8)
    ax.set_title(f"session of {session.subject}: truth, and what the monitor said at each "
                 "frame (darker = later segment; bars: reported repetitions)", fontsize=9,
                 loc="left")
    _save(fig, Path(png))
    atomic_write_csv(csv, table)
    return table


def delays(matches: pd.DataFrame, png, csv) -> None:
    """Distributions of onset and end delays (ms) of matched repetitions, per action."""
    sns.set_theme(style="whitegrid")
    long = matches.melt(id_vars=["action"], value_vars=["onset_delay_ms", "first_delay_ms",
                                                        "end_delay_ms"],
                        var_name="delay", value_name="ms")
    long["delay"] = long.delay.map({"onset_delay_ms": "onset vs movement onset",
                                    "first_delay_ms": "onset vs first frame",
                                    "end_delay_ms": "end vs last frame"})
    fig, ax = plt.subplots(figsize=(7, 3.6))
    sns.boxplot(long, x="delay", y="ms", hue="action", ax=ax, fliersize=2)
    ax.axhline(300, color="grey", ls="--", lw=1)
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xlabel("")
    ax.set_ylabel("ms after the true frame (dashed: 300 ms)")
    _save(fig, Path(png))
    atomic_write_csv(csv, matches)


def detection_timeline(results, png, csv) -> pd.DataFrame:
    """One subject's real sessions, one row each: the true executions (colour by type)
    above, the monitor's detections (colour by the type it said, hatched where the
    exercise is wrong) below; grey frames are idle."""
    colours = {"correct": "#1b9e77", "too fast": "#d95f02", "low amplitude": "#7570b3",
               "": "#666666"}
    by_type = any(r.truth.execution.astype(str).str.len().gt(0).any() for r in results)
    if not by_type:  # no execution types: colour by action (sessions of several)
        names = sorted({a for r in results for a in r.truth.action} |
                       {e.action for r in results for e in r.events})
        colours = dict(zip(names, sns.color_palette("deep", len(names)).as_hex(),
                           strict=True))
    rows = []
    # one frame axis for all rows, its numbers under the last only (no row's numbers over
    # the next row)
    fig, axes = plt.subplots(len(results), 1, figsize=(12, 0.9 * len(results) + 1),
                             squeeze=False, sharex=True, layout="constrained")
    for ax, r in zip(axes[:, 0], results, strict=True):
        for row in r.truth.itertuples():
            ax.broken_barh([(row.first, row.last - row.first + 1)], (1, 0.8),
                           color=colours.get(row.execution if by_type else row.action,
                                             "#666666"))
            rows.append({"subject": r.subject, "exercise": r.exercise, "kind": "truth",
                         "first": row.first, "last": row.last, "execution": row.execution,
                         "action": row.action})
        for e in r.events:  # hatched: no execution of its action where it lies
            wrong = not any(row.action == e.action and min(e.last, row.last) >= max(
                e.first, row.first) for row in r.truth.itertuples())
            ax.broken_barh([(e.first, e.last - e.first + 1)], (0, 0.8),
                           color=colours.get(e.execution if by_type else e.action,
                                             "#666666"),
                           hatch="//" if wrong else None, edgecolor="k" if wrong else None)
            rows.append({"subject": r.subject, "exercise": r.exercise, "kind": "detection",
                         "first": e.first, "last": e.last, "execution": e.execution,
                         "action": e.action})
        ax.set_yticks([0.4, 1.4], ["detected", "truth"])
        ax.set_ylabel(r.exercise, rotation=0, labelpad=20)
    axes[0, 0].set_xlim(0, max([x.last for r in results for x in r.truth.itertuples()]
                               + [0]) + 50)
    axes[-1, 0].set_xlabel(f"frame ({results[0].frame_rate:g} Hz)" if results else "frame")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for k, c in colours.items() if k]
    fig.legend(handles, [k for k in colours if k], loc="outside upper center",
               ncol=min(len(handles), 6) or 1)
    table = pd.DataFrame(rows)
    atomic_write_csv(csv, table)
    _save(fig, Path(png))
    return table
