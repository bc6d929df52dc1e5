"""The monitor's events on real sessions stay what they were: every event of the
own-template monitors on two physio-imu subjects' sessions (all 8 exercises, with every
template and without the session's own exercise) against the table the float64 detector
gave (`tests/baselines/physio-events.csv`, written by `tests/physio_events.py`). A change
of the detector's kernels or precision that moves one event fails here."""

from pathlib import Path

import pandas as pd
import pytest
from physio_events import physio_events

ROOT = Path(__file__).resolve().parents[1]
PHYSIO = ROOT.parent / "shared" / "data" / "physio-imu"


@pytest.mark.skipif(not PHYSIO.is_dir(), reason="../shared/data/physio-imu is absent")
def test_physio_events_are_those_of_the_float64_detector():
    want = pd.read_csv(ROOT / "tests" / "baselines" / "physio-events.csv",
                       keep_default_na=False)
    got = physio_events(PHYSIO)
    assert len(got) == len(want) == 477
    pd.testing.assert_frame_equal(got.astype(str), want.astype(str))
