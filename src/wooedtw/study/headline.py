"""The headline table of each study: what the report and a reader see first.

Small, rounded tables (CSV) built from a study's full tables: the methods ranked by mean
quality with their spread over folds (the per-action study), each design's detection
figures (the live study), each method's balanced accuracy and ROC AUC (the assessment).
The report shows them rendered (``workflow/report/headline*.rst``).
"""

from __future__ import annotations

import pandas as pd

#: the fractions observed shown beside the mean over all of them
SHOWN = (0.2, 0.6, 1.0)


def study_headline(summary: pd.DataFrame) -> pd.DataFrame:
    """Per method, best first: mean quality over the fractions (and its mean spread over
    folds and, where the summary has it, over CMA-ES seeds), and the quality at 20, 60 and
    100 % observed, mean +- sd over folds."""
    rows = []
    for method, g in summary.groupby("method", sort=False):
        row = {"method": method, "mean over fractions": g["mean"].mean(),
               "sd over folds": g["std"].mean()}
        if "sd_seeds" in g:
            row["sd over seeds"] = g["sd_seeds"].mean()
        for f in SHOWN:
            at = g[(g.fraction - f).abs() < 1e-9]
            row[f"{f:.0%} observed"] = (f"{at['mean'].iloc[0]:.3f} ± {at['std'].iloc[0]:.3f}"
                                        if len(at) else "")
        rows.append(row)
    table = pd.DataFrame(rows)
    # offline DTW has the complete input only: its mean is its one fraction's value
    table = table.sort_values("mean over fractions", ascending=False, kind="stable")
    return table.round(3).reset_index(drop=True)


def live_headline(summary: pd.DataFrame) -> pd.DataFrame:
    """Per design: detection F1 (precision, recall), false alarms per idle minute, action
    accuracy, onset and end delays, label agreement against its ceiling, time per frame."""
    rows = []
    for s in summary.itertuples():
        rows.append({"design": s.design, "F1": round(s.f1, 3),
                     "precision": round(s.precision, 3), "recall": round(s.recall, 3),
                     "false alarms per idle min": round(s.false_alarms_per_idle_min, 2),
                     "action accuracy": round(s.action_accuracy, 3),
                     "onset delay ms": s.onset_delay_ms_median,
                     "end delay ms": s.end_delay_ms_median,
                     "label agreement / ceiling":
                         f"{s.label_agreement:.3f} / {s.ceiling_agreement:.3f}",
                     "us per frame": round(s.us_per_frame_median, 1)})
    return pd.DataFrame(rows)


def assessment_headline(summary: pd.DataFrame) -> pd.DataFrame:
    """Per method, the balanced accuracy and ROC AUC of each action (mean over folds)."""
    table = summary.assign(value=[f"{b:.3f} / {a:.3f}" for b, a in
                                  zip(summary.balanced_accuracy, summary.roc_auc, strict=True)])
    wide = table.pivot(index="method", columns="action", values="value")
    order = list(dict.fromkeys(summary.method))
    wide = wide.reindex(order)
    wide.columns = [f"{c}: balanced accuracy / ROC AUC" for c in wide.columns]
    return wide.reset_index()


def continuous_headline(summary: pd.DataFrame) -> pd.DataFrame:
    """Per protocol and design, MTMM-DTW's figures and ours."""
    cols = {"missed_pct": "missed %", "false_alarms_pct_idle_intervals":
            "false alarms % of idle intervals",
            "false_alarms_pct_idle_1s": "false alarms % of idle intervals >= 1 s",
            "false_alarms_pct_idle_1s_any": "same, any overlap", "false_alarms_per_idle_min":
            "false alarms per idle min", "exercise_accuracy_pct": "exercise %",
            "exercise_type_accuracy_pct": "exercise and type %", "f1": "F1",
            "count_error_per_session": "count error per session",
            "false_alarms_per_execution": "false detections per execution",
            "us_per_frame_median": "us per frame"}
    table = summary[["protocol", "design", *cols]].rename(columns=cols)
    return table.round(3)
