"""The figures of one motor action, each a PNG with its numbers in a CSV beside it: the
segment signals of its data set (`segment_figure`) and the study's figures (`figures`).
matplotlib is loaded only when a figure is drawn.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.recording import load
from ..dtw.alignment import align, local_cost
from ..dtw.batch import prefix_length
from . import scoring
from .layout import read_folds, read_json, read_reference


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
