"""The assessment study's figures: seaborn PNGs, each next to the CSV behind it."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..data.files import atomic_write_csv
from .plots import _save, plt, sns

#: the methods drawn in the ROC figure, in legend order
ROC_METHODS = ("assessor", "assessor-uniform", "cost-threshold", "no-alignment",
               "personal-k3")


def roc_curves(pred: pd.DataFrame, png, csv) -> pd.DataFrame:
    """ROC curve per action (panels) and method (pooled test predictions of all folds)."""
    from sklearn.metrics import auc, roc_curve

    rows = []
    for (a, m), g in pred[pred.method.isin(ROC_METHODS)].groupby(["action", "method"]):
        y = ~g.correct.to_numpy(bool)
        if not 0 < y.sum() < len(y):
            continue
        fpr, tpr, _ = roc_curve(y, g.p_incorrect)
        label = f"{m} (AUC {auc(fpr, tpr):.2f})"
        rows += [{"action": a, "method": m, "label": label, "false_positive_rate": f,
                  "true_positive_rate": t} for f, t in zip(fpr, tpr, strict=True)]
    table = pd.DataFrame(rows)
    atomic_write_csv(csv, table)
    sns.set_theme(style="whitegrid")
    actions = list(dict.fromkeys(table.action))
    fig, axes = plt.subplots(1, len(actions), figsize=(4.6 * len(actions), 4.4), squeeze=False)
    palette = dict(zip(ROC_METHODS, sns.color_palette("colorblind", len(ROC_METHODS)),
                       strict=True))
    for ax, a in zip(axes[0], actions, strict=True):
        t = table[table.action == a]
        for m in ROC_METHODS:
            tm = t[t.method == m]
            if not tm.empty:
                ax.plot(tm.false_positive_rate, tm.true_positive_rate, color=palette[m],
                        label=tm.label.iloc[0], drawstyle="steps-post")
        ax.plot([0, 1], [0, 1], color="0.7", ls=":")
        ax.set(title=a, xlabel="correct judged incorrect (FPR)",
               ylabel="incorrect found (TPR)", xlim=(0, 1), ylim=(0, 1.01))
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Correct vs incorrect: ROC of the test subjects' repetitions (5 folds)")
    _save(fig, png)
    return table


def deviation_profiles(deviation: pd.DataFrame, png, csv) -> pd.DataFrame:
    """Per action: how far incorrect repetitions depart from correct executions, per joint
    and segment (mean |z| of incorrect minus that of correct test repetitions)."""
    order = {a: (list(dict.fromkeys(g.joint)), list(dict.fromkeys(g.segment)))
             for a, g in deviation.groupby("action", sort=False)}
    table = (deviation.groupby(["action", "joint", "segment", "correct"], sort=False)["z"]
             .mean().unstack("correct").reset_index())
    table["incorrect_minus_correct"] = table[False] - table[True]
    table = table.rename(columns={True: "correct_mean_abs_z", False: "incorrect_mean_abs_z"})
    table.columns.name = None
    atomic_write_csv(csv, table)
    sns.set_theme(style="white")
    actions = list(dict.fromkeys(table.action))
    fig, axes = plt.subplots(1, len(actions), figsize=(5.4 * len(actions), 6.4),
                             squeeze=False)
    for n, (ax, a) in enumerate(zip(axes[0], actions, strict=True)):
        t = table[table.action == a]
        grid = t.pivot(index="joint", columns="segment", values="incorrect_minus_correct")
        joints, segments = order[a]
        sns.heatmap(grid.loc[joints, segments], ax=ax, cmap="rocket_r", vmin=0,
                    yticklabels=n == 0 or joints != order[actions[0]][0],
                    cbar_kws={"label": "mean |z|, incorrect - correct"})
        ax.set(title=a, xlabel="", ylabel="")
        ax.tick_params(axis="x", rotation=40)
    fig.suptitle("Where incorrect executions depart from correct ones (joint x segment)")
    _save(fig, png)
    return table


def feedback_check(curves: pd.DataFrame, png, csv) -> None:
    """For a sample of incorrect repetitions: the joint and axis their first feedback line
    names, the repetition's excursion from rest against the reference's at the matched
    frame, the named segment shaded."""
    atomic_write_csv(csv, curves)
    sns.set_theme(style="whitegrid")
    if curves.empty:
        fig, ax = plt.subplots(figsize=(5, 2))
        ax.text(0.5, 0.5, "no incorrect repetition got feedback", ha="center")
        ax.axis("off")
        _save(fig, png)
        return
    keys = list(dict.fromkeys(zip(curves.action, curves.recording, strict=True)))
    cols = 3
    rows = int(np.ceil(len(keys) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 3.0 * rows), squeeze=False)
    for ax, (a, rid) in zip(axes.ravel(), keys, strict=False):
        c = curves[(curves.action == a) & (curves.recording == rid)]
        on = (c.segment == c.named_segment.iloc[0]).to_numpy()
        t = c.time_s.to_numpy()
        ax.fill_between(t, 0, 1, where=on, color="orange", alpha=0.2,
                        transform=ax.get_xaxis_transform(), label=c.named_segment.iloc[0])
        ax.plot(t, c.repetition_deg, label="this repetition")
        ax.plot(t, c.reference_deg, ls="--", label="reference (matched frame)")
        ax.set_title(f"{a} {rid}\n{c.text.iloc[0]}", fontsize=8)
        ax.set(xlabel="s", ylabel=f"{c.joint.iloc[0]} {c.axis.iloc[0]} (deg)")
        ax.legend(fontsize=6)
    for ax in axes.ravel()[len(keys):]:
        ax.axis("off")
    fig.tight_layout()
    _save(fig, png)
