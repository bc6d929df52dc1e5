"""Per-template onset factors from a person's own spread: where a template set holds
several executions of one kind (an action and execution type) by the same person, how far
the others lie from each template says how tolerant its threshold should be.

A template's **sibling ratio** is the largest detector ratio (`Detector`: the match's cost
over what standing still would cost along the template, the unit of `onset_factor`) of
its siblings' best complete match against it: a template its siblings match closely gets
a smaller one than a template they match loosely. Its **spread** is that ratio over the
median sibling ratio of the set's templates of the same execution type, clipped to
`BOUNDS`; an onset factor ``f`` of the type becomes ``f * spread ** exponent`` per
template (`with_spread`), so the type's factor keeps its meaning for a typical template.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from .detector import Detector, variants_of
from .template import Template

#: the spread is clipped to these (a template's factor moves by at most 2 ** exponent)
BOUNDS = (0.5, 2.0)


def best_ratio(template: Template, frames: np.ndarray, onset: float) -> float:
    """The lowest ratio of a complete match of `template` (its recorded side) in `frames`
    (compared as the template compares a stream)."""
    det = Detector(variants_of([replace(template, mirror=False)]), onset, 1.0)
    best = np.inf
    for t, f in enumerate(np.asarray(frames, dtype=np.float64)):
        det.step(np.ascontiguousarray(f), t)
        best = min(best, float(det.spring.end_ratio[0]))
    return best


def sibling_ratios(templates: Sequence[Template], onset: float) -> np.ndarray:
    """Per template, the largest ratio of its siblings' (the other templates of its
    action and execution type) best match against it; NaN where it has none.

    Parameters
    ----------
    templates : sequence of Template
        One person's templates (siblings are only meaningful within a person).
    onset : float
        The detector's onset share (`MonitorConfig.onset`).
    """
    out = np.full(len(templates), np.nan)
    for v, t in enumerate(templates):
        ratios = [best_ratio(t, u.variants()[0][1], onset) for x, u in enumerate(templates)
                  if x != v and u.action == t.action and u.execution == t.execution]
        if ratios:
            out[v] = max(ratios)
    return out


def spreads(templates: Sequence[Template], ratios: np.ndarray) -> np.ndarray:
    """Per template, its sibling ratio over the median of its execution type's, clipped
    to `BOUNDS`; 1 where it has no sibling ratio."""
    ratios = np.asarray(ratios, dtype=np.float64)
    if ratios.shape != (len(templates),):
        raise ValueError(f"ratios: expected {len(templates)} values, got {ratios.shape}")
    out = np.ones(len(templates))
    for v, t in enumerate(templates):
        same = [r for u, r in zip(templates, ratios, strict=True)
                if u.execution == t.execution and np.isfinite(r)]
        if np.isfinite(ratios[v]) and same and np.median(same) > 0:
            out[v] = np.clip(ratios[v] / np.median(same), *BOUNDS)
    return out


def with_spread(templates: Sequence[Template], factors: Sequence[float],
                spread: np.ndarray, exponent: float) -> list[Template]:
    """The templates with onset factor ``factors[v] * spread[v] ** exponent``."""
    if not 0 <= exponent <= 4:
        raise ValueError(f"exponent: must be in [0, 4], got {exponent}")
    return [replace(t, onset_factor=float(f) * float(s) ** exponent)
            for t, f, s in zip(templates, factors, spread, strict=True)]
