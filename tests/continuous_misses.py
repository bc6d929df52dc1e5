"""Why the own-templates protocol misses what it misses, on a finished physio-imu run.

``python tests/continuous_misses.py RUN_FOLDER [correct low-amplitude too-fast]`` reruns
the own-templates protocol of `wooedtw.study.physio_sessions` over every test session of the
run (``snakemake --configfile config/physio-imu.yaml`` in RUN_FOLDER) with one set of
onset factors for every subject (default 0.2 0.5 0.5, the most common leave-one-subject-
out choice), and prints its figures, every miss by reason (`physio_sessions.miss_reasons`),
the confusion of execution types, and how many undetected executions lie inside a
repetition the monitor followed but abandoned without an event (and where its estimate
was then): the cause docs/continuous.md describes. About 20 s.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from wooedtw.data.readers.physio_imu import read_sessions
from wooedtw.data.recording import load
from wooedtw.live import follower
from wooedtw.live.monitor import Monitor, MonitorConfig
from wooedtw.study import physio_sessions
from wooedtw.study.layout import Results

KINDS = ("correct", "low amplitude", "too fast")


def run(root: Path, factors: dict[str, float]):
    """The protocol's results and the followers abandoned (subject, exercise, first frame,
    last frame, estimate's share of the template then)."""
    layout = Results(root / "results")
    actions = sorted(p.name for p in (root / "results").glob("e[0-9]*") if p.is_dir())
    templates = {a: load(layout.templates(a)) for a in actions}
    sessions = [ps for a in actions for ps in read_sessions(layout.sessions(a), a)]
    abandoned, where = [], {}
    step = follower.Follower.step

    def watched(self, t, calm):  # note every repetition given up without an event
        res = step(self, t, calm)
        if self.outcome == "abandoned":
            n = self._tmpl_of[self.active].n_frames
            abandoned.append((*where["at"], self.first, t, self.aligners[self.active].end / n))
        return res

    follower.Follower.step = watched
    try:
        results = []
        for s in sorted({ps.subject for ps in sessions}):
            mon = Monitor(physio_sessions.with_factors(physio_sessions.own_templates(templates, s),
                                                  factors), MonitorConfig())
            for ps in (p for p in sessions if p.subject == s):
                where["at"] = (s, ps.session.actions[0])
                results.append(physio_sessions.run_session(mon, ps))
    finally:
        follower.Follower.step = step
    return results, pd.DataFrame(abandoned, columns=["subject", "exercise", "first", "last",
                                                     "estimate_share"])


def main(argv: list[str]) -> int:
    root = Path(argv[0])
    factors = dict(zip(KINDS, map(float, argv[1:4] or (0.2, 0.5, 0.5)), strict=True))
    results, abandoned = run(root, factors)
    fig = physio_sessions.figures(results)
    print(f"onset factors {factors}")
    for k in ("detections", "matched", "missed_pct", "false_alarms_pct_idle_intervals",
              "false_alarms", "exercise_accuracy_pct", "exercise_type_accuracy_pct", "f1"):
        print(f"  {k}: {fig[k]:.3f}" if isinstance(fig[k], float) else f"  {k}: {fig[k]}")
    reasons = physio_sessions.miss_reasons(results)
    print(pd.crosstab(reasons.execution, reasons.reason, margins=True))
    matched = pd.concat([physio_sessions.match(r)[0] for r in results])
    print(pd.crosstab(matched.execution, matched.detected_execution, margins=True))
    inside = 0
    missed = reasons[reasons.reason == "not detected"]
    for _, q in missed.iterrows():
        r = next(x for x in results if (x.subject, x.exercise) == (q.subject, q.exercise))
        t = r.truth[r.truth.repetition == q.repetition].iloc[0]
        a = abandoned[(abandoned.subject == q.subject) & (abandoned.exercise == q.exercise)]
        inside += bool(((a["first"] <= t["last"]) & (a["last"] >= t["first"])).any())
    print(f"not detected: {len(missed)}, inside a followed repetition abandoned without an "
          f"event: {inside}; {len(abandoned)} abandoned, estimate at a median "
          f"{abandoned.estimate_share.median():.0%} of the template then")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
