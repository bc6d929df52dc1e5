"""Every event of the own-template monitors on some physio-imu subjects' sessions, as a
table: the fingerprint `test_monitor_events.py` holds the monitor to.

    python tests/physio_events.py ../shared/data/physio-imu tests/baselines/physio-events.csv

writes the baseline (run it with the code whose events are the reference)."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from wooedtw.data.imu import ImuRepresentation
from wooedtw.data.readers.physio_imu import EXERCISES, action_name, read_exercise
from wooedtw.live.monitor import Monitor, MonitorConfig
from wooedtw.study.physio_sessions import own_templates, with_factors

#: two subjects, every exercise (s1 and s3: the most and fewest false alarms at the
#: published operating point), at the onset factors most subjects got there
SUBJECTS = (1, 3)
FACTORS = {"correct": 0.5, "low amplitude": 0.2, "too fast": 0.2}
COLUMNS = ("subject", "exercise", "without", "action", "side", "first", "last", "detected",
           "reported", "execution", "complete")


def physio_events(root, subjects=SUBJECTS, factors=FACTORS) -> pd.DataFrame:
    """The events of each subject's own-template monitor on their sessions, with every
    template and without the session's exercise ('without' names it)."""
    rep = ImuRepresentation(channels=("acc", "gyr", "mag"))
    templates, sessions = {}, []
    for e in EXERCISES:
        _, tm, ss = read_exercise(root, e, rep, subjects=subjects)
        templates[action_name(e)] = tm
        sessions += ss
    rows = []
    for s in subjects:
        base = with_factors(own_templates(templates, f"s{s}"), factors)
        for ps in (p for p in sessions if p.subject == f"s{s}"):
            exercise = ps.session.actions[0]
            for without in ("", exercise):
                # every repetition followed (rejection off): the detector's and follower's
                # events, which rejection only takes away from (tests/test_open_set.py)
                mon = Monitor([t for t in base if t.action != without],
                              MonitorConfig(reject_factor=0.0))
                for frame in ps.session.stream():
                    mon.push(frame)
                mon.finish()
                rows += [(ps.subject, exercise, without, e.action, e.side, e.first, e.last,
                          e.detected, e.reported, e.execution, e.complete)
                         for e in mon.events]
    return pd.DataFrame(rows, columns=list(COLUMNS))


if __name__ == "__main__":
    physio_events(Path(sys.argv[1])).to_csv(sys.argv[2], index=False)
