"""How well a left-limb subject's mirrored standing pose fits a right-limb subject's.

``python tests/mirroring.py [UI-PRMD folder]`` prints, for UI-PRMD's inline lunge (m03:
s02, s07 and s10 lead with the left leg), the median cost (mean over joints of
1 - |q . q'|) of standing poses against every right-leg subject's: right-leg subjects as
recorded, left-leg ones as recorded, mirrored by the rule before 0.4 (every joint's y
axis) and by the stated reflection (`wooedtw.data.mirroring`); then the same per joint.
`tests/test_mirroring.py` holds the figures' bounds.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from wooedtw.data.mirroring import Reflection
from wooedtw.data.readers.uiprmd import UIPRMDOptions, read_uiprmd
from wooedtw.live.template import rest_pose

LEFT = {"s02", "s07", "s10"}


def standing_costs(folder) -> pd.DataFrame:
    """Per joint and way of comparing: the median standing-pose cost."""
    ds = read_uiprmd(folder, UIPRMDOptions(movement="m03"))
    rules = {"left, mirrored (before 0.4)": Reflection.of(ds.joint_names, "y"),
             "left, mirrored (stated)": ds.mirror()}
    rest = {r.id: rest_pose(r.rotations[:30]) for r in ds.recordings}
    out = {k: [] for k in ["right, as recorded", "left, as recorded", *rules]}
    for ref in [r for r in ds.recordings if r.subject not in LEFT]:
        y = rest[ref.id]
        for r in ds.recordings:
            if r.subject == ref.subject:
                continue
            x = rest[r.id]
            if r.subject not in LEFT:
                out["right, as recorded"].append(1 - np.abs((x * y).sum(-1)))
                continue
            out["left, as recorded"].append(1 - np.abs((x * y).sum(-1)))
            for name, refl in rules.items():
                out[name].append(1 - np.abs((refl.apply(x) * y).sum(-1)))
    table = pd.DataFrame({k: np.median(np.array(v), axis=0) for k, v in out.items()},
                         index=list(ds.joint_names))
    table.loc["mean over joints"] = [np.median(np.array(v).mean(axis=1)) for v in out.values()]
    return table


if __name__ == "__main__":
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/ui-prmd")
    print(standing_costs(root).round(3).to_string())
