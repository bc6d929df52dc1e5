"""Which side led a one-sided movement, and a data set brought to one side.

The leading side is the one whose joints turn further from the recording's standing pose
(its first segment): the forward leg of a lunge, the raised leg or arm. A data set of a
one-sided movement holds both sides' executions; `to_one_side` mirrors (`Dataset.mirror`)
the recordings of the less common side, so that every recording meets a reference of its
own side and their segment truth stays as it was.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from .._messages import say
from .mirroring import partner, side_of
from .recording import Dataset, Recording
from .rotations import rest_pose


def _relative_angles(rec: Recording) -> np.ndarray:
    """Per frame and joint, degrees turned from the mean standing pose (T, K)."""
    q = np.asarray(rec.rotations, dtype=float)
    seg = np.asarray(rec.segments)
    mean = rest_pose(q[seg == seg[0]])
    dot = np.abs(np.einsum("tkc,kc->tk", q, mean))  # |w| of mean^-1 q
    return np.degrees(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))


def lead_sides(ds: Dataset) -> pd.DataFrame:
    """Per recording: mean degrees turned from standing by the left and the right joint
    of the pair that tells the sides apart best (the largest median difference over the
    data set: the forward femur of a lunge, the raised shoulder), and the side that led
    (the one that turned further). ValueError if no joint pairs."""
    names = list(ds.joint_names)
    pairs = [(k, names.index(partner(n, names))) for k, n in enumerate(names)
             if side_of(n, names) == "left"]
    if not pairs:
        raise ValueError(f"{ds.action}: no left and right joints to tell the sides apart")
    deg = np.array([np.percentile(_relative_angles(r), 95, axis=0) for r in ds.recordings])
    diff = np.array([deg[:, a] - deg[:, b] for a, b in pairs])  # (pairs, recordings)
    best = int(np.argmax(np.median(np.abs(diff), axis=1)))
    a, b = pairs[best]
    return pd.DataFrame({"recording": [r.id for r in ds.recordings],
                         "subject": [r.subject for r in ds.recordings],
                         "pair": f"{names[a]} / {names[b]}", "left_deg": deg[:, a],
                         "right_deg": deg[:, b],
                         "side": np.where(deg[:, a] > deg[:, b], "left", "right")})


def to_one_side(ds: Dataset) -> tuple[Dataset, pd.DataFrame]:
    """The data set with every recording of the less common leading side mirrored (ties:
    the right side is kept), and the table of `lead_sides` with a column ``mirrored``."""
    table = lead_sides(ds)
    n_left = int((table["side"] == "left").sum())
    keep = "left" if n_left > len(table) - n_left else "right"
    table["mirrored"] = table["side"] != keep
    refl = ds.mirror()
    recs = []
    for r, row in zip(ds.recordings, table.itertuples(), strict=True):
        rot = refl.apply(r.rotations) if row.mirrored else r.rotations
        held = r.missing
        if row.mirrored and held is not None:
            held = np.asarray(held)[:, refl.order()]
        recs.append(replace(r, rotations=rot, missing=held, side=row.side,
                            mirrored=bool(row.mirrored)))
    return replace(ds, recordings=tuple(recs), reflection=refl), table


def to_one_side_said(ds: Dataset, name: str) -> Dataset:
    """`to_one_side`, each recording's side said on stderr (a rule's log, the console)."""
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
