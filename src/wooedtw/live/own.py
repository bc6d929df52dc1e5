"""Templates from one's own annotated executions, without a study.

Given the executions of each action (data sets, e.g. from ``wooedtw ingest
--annotations``), `own_templates` makes the monitor's templates:

- **which executions** become templates (`use`): the first of each execution type
  (``first``, in time order), the first k of each type, all of them, or named ones;
- **joint weights** (`weights`): ``consistency`` (the default), ``movement``,
  ``uniform``, or weights given per action (e.g. CMA-ES weights a study optimised);
- **mirroring**: the actions in `mirror` are also met done with the other limb;
- the **cost scale** (`Template.cost_scale`) from the action's other executions, and
  their whole-body costs (`Template.own_costs`), by which the monitor rejects movement
  that is not the action (`wooedtw.live.open_set`);
- a channel that **never moves** in an action's executions (its largest turn from an
  execution's first frame under 2 degrees in all of them) gets weight 0, whatever the
  rule, and a warning names it (CMA-ES gave such bones large weights: they cost nothing).

The **consistency** rule weighs a joint by how far it moves in the template, discounted
by how differently the action's other executions move it: ``w = e^2 / (e + 3 s)``, with
``e`` the joint's mean distance from the template's rest over the template's frames and
``s`` the median over the other executions of its mean local cost along their offline
DTW alignment to the template (each relative to its own rest, on its better side where
mirrored). A joint that carries the movement the same way every time (a knee raise's
thigh) keeps its weight; one that moves, but differently each time (the arms during knee
raises), loses most of it; one that never moves (an Acclaim skeleton's fingers) gets
none. The same weights go to the detector (`Template.detector_weights`, as how far each
joint moves times them), so its ratios compare across templates as before. Where an
action has no other execution, the consistency cannot be judged: movement weights, and a
warning.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..data.recording import Dataset, Recording, load
from ..data.rotations import rest_pose
from ..dtw.alignment import align
from .detector import detector_weights
from .open_set import MIN_OWN, own_costs
from .template import Template, make_template

#: `own_templates`' weight rules
WEIGHT_RULES = ("consistency", "movement", "uniform")


def chosen(ds: Dataset, use: str | int | Sequence[str] = "first") -> list[Recording]:
    """The executions of `ds` that become templates: ``"first"`` (the first of each
    execution type, in time order), ``"all"``, an int k (the first k of each type), a
    string ``"first:k"``, or recording ids."""
    if isinstance(use, str) and (m := re.fullmatch(r"first:(\d+)", use)):
        use = int(m.group(1))
    if isinstance(use, str) and use not in ("first", "all"):
        use = [use]
    recs = sorted(ds.recordings, key=lambda r: r.id)
    if use == "all":
        return recs
    if isinstance(use, int) or use == "first":
        k = 1 if use == "first" else int(use)
        if k < 1:
            raise ValueError(f"use: first k needs k >= 1, got {k}")
        out, count = [], {}
        for r in recs:
            if count.get(r.execution, 0) < k:
                out.append(r)
                count[r.execution] = count.get(r.execution, 0) + 1
        return out
    ids = [i for i in use if i in {r.id for r in recs}]  # the named ones of this action
    if not ids:
        raise ValueError(f"use: none of {list(use)[:4]} is an execution of {ds.action}")
    return [ds[i] for i in ids]


def _mean_cost_per_joint(template: Template, rec: Recording) -> np.ndarray:
    """Per joint, the mean local cost of an execution against the template along their
    offline DTW alignment (uniform weights), on the template's better side."""
    seg = np.asarray(rec.segments)
    rest = rest_pose(rec.rotations[seg == seg[0]])
    ref = template.variants()[0][1]
    sides = [template.compared(rest, rec.rotations)]
    if template.mirror:
        sides.append(template.compared(template.mirrored(rest),
                                       template.mirrored(rec.rotations)))
    best = None
    for x in sides:
        path = align(x, ref, np.ones(ref.shape[1]), open_end=False).path
        cost = 1.0 - np.abs(np.einsum("pkc,pkc->pk", x[path[:, 0]], ref[path[:, 1]]))
        per = cost.mean(axis=0)
        if best is None or per.sum() < best.sum():
            best = per
    return best


def consistency_weights(template: Template, others: Sequence[Recording]) -> np.ndarray:
    """The consistency rule of the module docstring: per joint ``e^2 / (e + 3 s)``,
    scaled to mean 1 (movement weights where there are no `others`)."""
    (_, ref, rest, _), = template.variants()[:1]
    still = template.still_pose(rest)
    e = (1.0 - np.abs(np.einsum("mkc,kc->mk", ref, still))).mean(axis=0)
    s = (np.median(np.stack([_mean_cost_per_joint(template, r) for r in others]), axis=0)
         if others else np.zeros_like(e))
    w = e * e / np.maximum(e + 3.0 * s, 1e-12)
    if not w.sum() > 0:
        return np.ones_like(w)
    return w / w.mean()


#: a channel whose largest turn from an execution's first frame stays under this many
#: degrees in every execution of an action never moves in it: its weight is 0
STILL_DEG = 2.0


def unmoving(ds: Dataset, degrees: float = STILL_DEG) -> np.ndarray:
    """Per channel, whether it never moves in the action's executions: its largest turn
    (rotation angle, or a lifted vector's angle) from each execution's first frame stays
    under `degrees` in all of them (an Acclaim skeleton's fingers, a unit left on the
    table)."""
    peak = np.zeros(len(ds.joint_names))
    for r in ds:
        q = np.asarray(r.rotations)
        cos = np.clip(np.abs(np.einsum("tkc,kc->tk", q, q[0])), 0.0, 1.0)
        peak = np.maximum(peak, np.degrees(2 * np.arccos(cos)).max(axis=0))
    return peak < degrees


def _without_still(w: np.ndarray, still: np.ndarray) -> np.ndarray:
    """Weights with the channels that never move at 0 (all of them kept if none moves)."""
    if still.all():
        return w
    w = np.where(still, 0.0, w)
    return w / w.mean() if w.mean() > 0 else w


def own_templates(datasets: Mapping[str, Dataset], use: str | int | Sequence[str] = "first",
                  weights: str | Mapping[str, np.ndarray] = "consistency",
                  mirror: Collection[str] = (), warn: Callable[[str], None] | None = None
                  ) -> list[Template]:
    """Templates of each action's executions (see the module docstring).

    Parameters
    ----------
    datasets : mapping of action -> Dataset
        The executions of each action (the same channels in all).
    use : 'first', 'all', int, 'first:k' or sequence of ids
        Which executions become templates (`chosen`).
    weights : 'consistency', 'movement', 'uniform' or mapping of action -> weights
    mirror : collection of str
        Actions also met done with the other limb.
    warn : callable(str), optional
        Hears where a cost scale or the consistency cannot be estimated (one execution
        only).
    """
    if isinstance(weights, str) and weights not in WEIGHT_RULES:
        raise ValueError(f"weights: one of {', '.join(WEIGHT_RULES)} or weights per action, "
                         f"got {weights!r}")
    unknown = sorted(set(mirror) - set(datasets))
    if unknown:
        raise ValueError(f"mirror: {unknown} are not actions ({', '.join(datasets)})")
    if not isinstance(use, str | int):
        known = {r.id for ds in datasets.values() for r in ds}
        unknown = [i for i in use if i not in known]
        if unknown:
            raise ValueError(f"use: no execution {unknown[0]!r}")
    names = None
    out = []
    for action, ds in datasets.items():
        if not len(ds):
            raise ValueError(f"{action}: no executions")
        if names is not None and ds.joint_names != names:
            raise ValueError(f"{action}: other channels than the other actions'")
        names = ds.joint_names
        k = len(ds.joint_names)
        still = unmoving(ds)
        if still.any() and warn is not None:
            idle = [n for n, x in zip(ds.joint_names, still, strict=True) if x]
            warn(f"{action}: {len(idle)} channels never move in its executions (under "
                 f"{STILL_DEG:g} deg): weight 0 ({', '.join(idle[:6])}"
                 f"{' ...' if len(idle) > 6 else ''})")
        for ref in chosen(ds, use):
            others = [r for r in ds if r.id != ref.id]
            if not others and warn is not None:
                warn(f"{action}: {ref.id} is its only execution: cost scale 1.0 and "
                     "movement weights (nothing to estimate them from)")
            if len(others) < MIN_OWN and warn is not None:
                warn(f"{action}: {len(others)} execution(s) besides {ref.id}: too few for "
                     "the spread that rejects movement no template is of (it needs "
                     f"{MIN_OWN}); its template counts whatever it follows")
            base = np.ones(k) if isinstance(weights, str) else np.asarray(weights[action],
                                                                          dtype=np.float64)
            t = make_template(ds, ref.id, _without_still(base, still),
                              [r.id for r in others], mirror=action in mirror, action=action)
            t = replace(t, own_costs=own_costs(t, others))
            if weights == "uniform" or not isinstance(weights, str):
                out.append(t)
                continue
            (_, rr, rest, _), = t.variants()[:1]
            if weights == "consistency" and others:
                w = _without_still(consistency_weights(t, others), still)
                out.append(replace(t, weights=w, detector_weights=detector_weights(
                    rr, w, t.still_pose(rest))))
            else:  # movement: the follower's as the detector's own rule weighs
                out.append(replace(t, weights=_without_still(detector_weights(
                    rr, np.ones(k), t.still_pose(rest)), still)))
    return out


def execution_sets(paths: Sequence, recordings: Sequence[str] = ()) -> dict:
    """The executions of each action from folders: a data set folder (one action), or
    what ``wooedtw ingest --annotations`` wrote (its ``executions/<label>`` folders); with
    `recordings`, only the executions cut from those (by id, ``<recording>_<k>``)."""
    out = {}
    found: set[str] = set()
    for p in map(Path, paths):
        folders = ([p] if (p / "dataset.json").is_file() else
                   sorted(q for q in (p / "executions").glob("*") if q.is_dir()))
        if not folders:
            raise ValueError(f"{p}: neither a data set nor an ingest folder with "
                             "executions/<label>/")
        for f in folders:
            ds = load(f)
            if recordings:
                found |= {r.id.rsplit("_", 1)[0] for r in ds}
                ds = ds.subset(r.id for r in ds if r.id.rsplit("_", 1)[0] in recordings)
                if not len(ds):
                    continue
            if ds.action in out:
                raise ValueError(f"{f}: action {ds.action!r} twice")
            out[ds.action] = ds
    unknown = [r for r in recordings if r not in found]
    if unknown:  # every one named must name some: a typo would drop it in silence
        known = sorted(found)
        raise ValueError(f"--recordings: {unknown[0]!r} names no recording of the executions "
                         f"in {', '.join(map(str, paths))} ({', '.join(known[:6])}"
                         f"{' ...' if len(known) > 6 else ''})")
    if not out:
        raise ValueError(f"--recordings: no execution of {list(recordings)} in "
                         f"{', '.join(map(str, paths))}")
    return out
