"""The onset factors of templates, chosen on sessions with truth: each template's
`onset_factor` from a grid, one template at a time (`choose_factors`), by how a monitor
with them does on the sessions (`threshold_key`: the pooled detection F1, then the label
agreement). The live-sessions study, ``wooedtw templates --choose-onset`` and
``wooedtw templates-from --sessions`` all choose them so.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from ..live.monitor import Monitor, MonitorConfig
from ..live.template import Template
from . import live_metrics as metrics

#: onset factors tried for each template (the live-sessions study's and ``wooedtw
#: templates --choose-onset``'s default)
DEFAULT_GRID = (0.4, 0.5, 0.6)


def spread(items: Sequence, n: int) -> list:
    """At most `n` of `items`, spread evenly and deterministically over them."""
    return list(items)[::max(1, len(items) // n)][:n]


def threshold_key(templates: Sequence[Template], factors: Sequence[float], sessions,
                  config: MonitorConfig | None = None, classifier=None,
                  design: type = Monitor) -> tuple[float, float]:
    """How well `templates` with these `onset_factor` values do on `sessions`: the pooled
    detection F1 (rounded to 9 digits, so that equal counts tie) and the mean label
    agreement, higher better (the key of `choose_factors`)."""
    tmpl = [replace(t, onset_factor=f) for t, f in zip(templates, factors, strict=True)]
    tot, agree = np.zeros(3), []
    for sess in sessions:
        act, seg, ev, _ = metrics.run(design(tmpl, config, classifier), sess)
        m, _ = metrics.match(sess, ev)
        tot += (len(m), len(ev), len(sess.recordings))
        agree.append(metrics.agreement(sess, act, seg))
    f1 = 2 * tot[0] / (tot[1] + tot[2]) if tot[1] + tot[2] else 0.0
    return round(f1, 9), float(np.mean(agree)) if agree else 0.0


def choose_factors(n: int, grid: Sequence[float], start: float,
                   key: Callable[[tuple], tuple], per_template: bool = True,
                   ) -> tuple[tuple[float, ...], tuple]:
    """Each of `n` templates' `onset_factor` from `grid`, one template at a time (from all
    at `start`, the others held): the value with the best `key` of the factors (higher is
    better); on a tie the current value stays. One pass, 1 + n (len(grid) - 1) keys at
    most, where the full grid would take len(grid) ** n. Without `per_template`, one value
    of `grid` for all (on a tie, `start` if it is in the grid, else the first).

    Returns
    -------
    factors : tuple of float
    key : the key of those factors
    """
    cache = {}

    def score(factors):
        if factors not in cache:
            cache[factors] = key(factors)
        return cache[factors]

    if not per_template:
        uniform = max(((float(g),) * n for g in grid),
                      key=lambda c: (score(c), c[0] == start))
        return uniform, score(uniform)
    current = (float(start),) * n
    for k in range(n):
        for g in grid:
            trial = current[:k] + (float(g),) + current[k + 1:]
            if score(trial) > score(current):
                current = trial
    return current, score(current)


def sessions_fit(templates: Sequence[Template], sessions, names: Sequence) -> None:
    """ValueError naming the session (`names`: its folder) whose frames are not the
    templates' channels or whose actions are none of the templates' (an ingest of other
    channels or of other actions: every factor would score F1 0)."""
    k = len(templates[0].joint_names)
    actions = {t.action for t in templates}
    for s, name in zip(sessions, names, strict=True):
        if s.frames.shape[1] != k:
            raise ValueError(f"{name}: a session of {s.frames.shape[1]} channels, the "
                             f"templates have {k} ({', '.join(templates[0].joint_names[:3])}"
                             " ...): not of the same ingest")
        if not actions & set(s.actions):
            raise ValueError(f"{name}: its actions ({', '.join(s.actions)}) are none of the "
                             f"templates' ({', '.join(sorted(actions))})")


def onset_factors_on_sessions(templates: Sequence[Template], sessions,
                              grid: Sequence[float], config: MonitorConfig | None = None,
                              classifier=None, progress=None) -> list[Template]:
    """One onset factor per action, from `grid`, chosen on a user's own sessions with
    truth (`choose_factors` by the pooled F1, then the label agreement)."""
    actions = list(dict.fromkeys(t.action for t in templates))
    config = config or MonitorConfig()

    def key(factors):
        f = dict(zip(actions, factors, strict=True))
        return threshold_key(templates, [f[t.action] for t in templates], sessions, config,
                             classifier)

    factors, best = choose_factors(len(actions), grid, config.onset_factor, key)
    f = dict(zip(actions, factors, strict=True))
    if progress is not None:
        progress(f"onset factors on {len(sessions)} sessions: "
                 f"{', '.join(f'{a} {v}' for a, v in f.items())} (F1 {best[0]:.3f})")
    return [replace(t, onset_factor=f[t.action]) for t in templates]
