"""The recordings study's figures (`wooedtw.study.recordings`, `wooedtw.study.open_set_figures`):
MTMM-DTW's figures per protocol as the physiotherapy study gives them, leave one exercise
out (and within one body part) as false alarms per execution left out, and false alarms
on labelled movements no template is of; on sessions with known truth, then end to end
on generated recordings and on the CMU sessions."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wooedtw.cli import main as cli
from wooedtw.data.synth_imu import write_recordings
from wooedtw.live.events import Repetition
from wooedtw.study import recordings
from wooedtw.study.open_set_figures import (
    left_out_figures,
    pooled_figures,
    restricted,
    segment_of,
    unknown_movements,
)
from wooedtw.study.physio_sessions import SessionResult, figures

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT.parent / "shared" / "data" / "cmu-mocap6-s13"
needs_cmu = pytest.mark.skipif(not (CMU / "amc").is_dir(),
                               reason=f"CMU mocap6 data not found at {CMU}")
RATE = 10.0  # frames per second of the hand-made sessions


def rep(first, last, action="squat"):
    return Repetition(action, "as recorded", first, last, first, last, 1.0, 1.0,
                      (last - first + 1) / RATE, 1.0)


def session(truth, events, n=200, name="s1", execution=""):
    """A session of `n` frames: `truth` (first, last, action) executions, idle between."""
    t = pd.DataFrame([{"repetition": k, "action": a, "recording": f"{name}_{k}",
                       "first": f, "last": b, "correct": None, "execution": execution}
                      for k, (f, b, a) in enumerate(truth)])
    busy = np.zeros(n + 2, bool)  # a busy frame either side: the runs' edges
    busy[[0, -1]] = True
    for f, b, _ in truth:
        busy[f + 1:b + 2] = True
    edges = np.flatnonzero(np.diff(busy.astype(np.int8)))  # idle starts, then ends
    idle = [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return SessionResult("p1", truth[0][2] if truth else "", t, list(events), idle, RATE,
                         10.0, name)


# --------------------------------------------------------------------------- known truth


def test_a_detection_in_an_idle_interval_is_a_false_alarm_in_the_figures():
    # two squats (frames 20-39, 60-79), one knee raise (120-139); idle 0-19, 40-59,
    # 80-119 (4 s), 140-199 (6 s)
    truth = [(20, 39, "squat"), (60, 79, "squat"), (120, 139, "knee")]
    events = [rep(21, 40), rep(60, 78, "knee"), rep(90, 105), rep(150, 152, "knee"),
              rep(30, 44)]
    fig, table = recordings.figures_of([session(truth, events)], "own templates", "s0")
    assert fig["found"] == 2 and fig["false_alarms"] == 3 and fig["matched"] == 2
    assert fig["missed_pct"] == pytest.approx(100 / 3)
    # idle intervals of >= 1 s: all four; two false alarms lie wholly in one each, the
    # third (30-44, IoU 0.4 with a squat) a third in 40-59: hit by any overlap only
    assert fig["false_alarms_pct_idle_1s"] == pytest.approx(50.0)
    assert fig["false_alarms_pct_idle_1s_any"] == pytest.approx(75.0)
    assert fig["false_alarms_per_idle_min"] == pytest.approx(3 / (140 / RATE / 60))
    assert fig["exercise_accuracy_pct"] == pytest.approx(50.0)  # a squat taken for a knee
    assert np.isnan(fig["exercise_type_accuracy_pct"])  # no execution types named
    assert fig["count_error_per_session"] == 2.0
    assert fig["f1"] == pytest.approx(2 * 2 / (3 + 5))
    assert fig["right_action_pct"] == pytest.approx(100 / 3)
    assert dict(zip(table.action, table.found, strict=True)) == {"knee": 0, "squat": 2}
    # the figures the physiotherapy study gives, the same where both have them
    physio = figures([session(truth, events)])
    assert {k: fig[k] for k in physio if k != "exercise_type_accuracy_pct"} == pytest.approx(
        {k: v for k, v in physio.items() if k != "exercise_type_accuracy_pct"}, nan_ok=True)
    typed, _ = recordings.figures_of([session(truth, events, execution="slow")], "p", "s0")
    assert typed["exercise_type_accuracy_pct"] == 0.0  # events name no type: all wrong


def test_leaving_an_exercise_out_counts_false_alarms_per_execution_left_out():
    # squats 20-39 and 60-79, knee raise 120-139; the run has knee templates only
    truth = [(20, 39, "squat"), (60, 79, "squat"), (120, 139, "knee")]
    on_squat = rep(22, 38, "knee")  # the knee template firing on a squat
    in_idle = rep(90, 100, "knee")
    on_knee = rep(121, 139, "knee")  # the execution its template is of: no false alarm
    res = [session(truth, [on_squat, in_idle, on_knee])]
    got = left_out_figures(res, "squat", ["knee"])
    assert got == {"sessions": 1, "executions": 2, "detections": 1,
                   "detections_per_execution": 0.5, "false_alarms": 2,
                   "false_alarms_per_execution": 1.0}
    # kept the knee raise but not a third action: its executions are no match either
    three = [session([*truth, (160, 179, "jack")], [on_squat, rep(160, 179, "knee")])]
    assert left_out_figures(three, "squat", ["knee"])["false_alarms"] == 2
    assert left_out_figures(three, "squat", ["knee", "jack"])["false_alarms"] == 1
    assert list(restricted(three[0], ["knee"]).truth.action) == ["knee"]
    pooled = pooled_figures([("squat", ["knee"], res), ("knee", ["squat"],
                                                        [session(truth, [rep(121, 139)])])])
    # 3 executions left out (2 squats, 1 knee): 2 + 1 false alarms, 1 + 1 on them
    assert pooled["left_out_executions"] == 3 and pooled["false_alarms"] == 3
    assert pooled["false_alarms_per_execution"] == pytest.approx(1.0)
    assert pooled["left_out_detections_per_execution"] == pytest.approx(2 / 3)
    assert pooled["matched"] == 1 and pooled["executions"] == 1 + 2  # the kept ones


def test_false_alarms_on_movements_without_templates_name_the_movement_and_template():
    truth = [(20, 39, "squat")]
    segs = pd.DataFrame({"recording": "s1", "label": ["squat", "arm circle", "twist"],
                         "first": [0, 50, 150], "last": [49, 149, 199]})
    events = [rep(20, 39), rep(45, 60, "jack"), rep(100, 110, "jack"), rep(120, 130),
              rep(145, 160, "jack")]
    res = [session(truth, events), session([(20, 39, "squat")], [], name="s2")]
    assert [segment_of(e, segs) for e in events] == ["squat", "arm circle", "arm circle",
                                                     "arm circle", "twist"]
    table = unknown_movements(res, segs, {"squat", "jack"}).set_index("movement")
    assert table.loc["arm circle", "false_alarms"] == 3  # 45-60 lies mostly in it
    assert table.loc["arm circle", "fired"] == "jack 2; squat 1"
    assert table.loc["arm circle", "minutes"] == pytest.approx(100 / RATE / 60)
    assert table.loc["twist", "false_alarms_per_min"] == pytest.approx(1 / (50 / RATE / 60))
    assert table.loc["all", "false_alarms"] == 4 and table.loc["all", "sessions"] == 2
    assert table.loc["all", "false_alarms_per_session"] == 2.0
    assert "squat" not in table.index  # the matched squat, and a label with templates
    # a label with a template is no unknown movement, even where it fires falsely
    assert "twist" not in unknown_movements(res, segs, {"squat", "twist"}).movement.values


# --------------------------------------------------------------------------- end to end


@pytest.fixture(scope="module")
def ingested(tmp_path_factory):
    w = tmp_path_factory.mktemp("recordings")
    write_recordings(w, subjects=("p1",), sessions=("s1", "s2"))
    assert cli(["ingest", "--format", "imu-table", str(w / "recordings"), str(w / "in"),
                "--annotations", str(w / "labels"), "--frame-rate", "24", "--option",
                "acc_unit=counts", "--option", "acc_factor=0.00059855", "--option",
                "gyr_unit=counts", "--option", "gyr_factor=0.00013323"]) == 0
    return w / "in"


def test_the_study_writes_the_figures_and_nothing_left_out_enters(ingested, tmp_path,
                                                                  monkeypatch):
    made = []
    real = recordings.own_templates

    def spy(sets, *args, **kwargs):
        made.append(set(sets))
        return real(sets, *args, **kwargs)

    monkeypatch.setattr(recordings, "own_templates", spy)
    actions = {"curl", "lateral raise", "press"}
    s2 = recordings.load_recordings(ingested)[1]["p1_s2"].session
    idle = s2.idle_intervals()
    a, b = max(idle, key=lambda x: x[1] - x[0])
    segs = pd.DataFrame({"recording": "p1_s2", "label": "wave", "first": [a],
                         "last": [b]})
    tables = recordings.run_study(ingested, tmp_path, recordings.Protocol(("p1_s1",)),
                                  body_parts={"curl": "elbow", "press": "elbow",
                                              "lateral raise": "shoulder"},
                                  segments=segs)
    summary = tables["summary"].set_index("protocol")
    assert list(summary.index) == ["own templates", "own templates, SPRING only",
                                   recordings.LEAVE_ONE_OUT, recordings.SAME_PART]
    for col in ("missed_pct", "false_alarms_pct_idle_1s", "false_alarms_pct_idle_1s_any",
                "false_alarms_per_idle_min", "exercise_accuracy_pct",
                "exercise_type_accuracy_pct", "f1", "count_error_per_session"):
        assert col in summary.columns
    own = summary.loc["own templates"]
    assert own.missed_pct == pytest.approx(100 - own.found_pct)
    assert own.unknown_movement_min == pytest.approx((b - a + 1) / 24 / 60, rel=0.1)
    # every template set is of all actions or lacks exactly those the rows leave out
    unknown = tables["unknown"]
    rows = unknown[unknown.left_out != "all"]
    assert sorted(map(sorted, (s for s in made if s != actions))) == sorted(
        sorted(actions - {x} if p == recordings.LEAVE_ONE_OUT else
               {"press": ["curl"], "curl": ["press"]}[x])
        for p, x in zip(rows.protocol, rows.left_out, strict=True))
    assert set(rows[rows.protocol == recordings.SAME_PART].left_out) == {"curl", "press"}
    pooled = unknown[unknown.left_out == "all"].set_index("protocol")
    mine = rows[rows.protocol == recordings.LEAVE_ONE_OUT]
    assert pooled.loc[recordings.LEAVE_ONE_OUT, "executions"] == mine.executions.sum()
    assert pooled.loc[recordings.LEAVE_ONE_OUT, "false_alarms_per_execution"] == \
        pytest.approx(mine.false_alarms.sum() / mine.executions.sum())
    assert summary.loc[recordings.LEAVE_ONE_OUT, "false_alarms_per_execution"] == \
        pytest.approx(pooled.loc[recordings.LEAVE_ONE_OUT, "false_alarms_per_execution"])
    events = tables["events"]
    assert set(events.movement) <= {"", "wave"}
    loo = events[events.protocol == recordings.LEAVE_ONE_OUT]
    assert loo.groupby("left_out").false_alarm.sum().reindex(mine.left_out, fill_value=0
                                                             ).tolist() == \
        mine.false_alarms.tolist()
    assert (events[events.protocol == "own templates"].left_out == "").all()
    for name in ("summary", "unknown", "unknown_movements", "events"):
        assert (tmp_path / f"{name}.csv").is_file()
    with pytest.raises(ValueError, match=r"recordings.body_parts.squat: not a label"):
        recordings.run_study(ingested, tmp_path / "x", recordings.Protocol(("p1_s1",)),
                             body_parts={"squat": "legs"})


def test_a_bad_body_parts_key_is_one_line_naming_it():
    cfg = {"format": "imu-table", "path": "x", "annotations": "y", "body_parts": ["legs"]}
    with pytest.raises(ValueError, match=r"^recordings.body_parts: a body part"):
        recordings.checked(cfg)


@needs_cmu
@pytest.mark.slow
def test_cmu_study_by_config(tmp_path):
    """The CMU sessions as config/cmu-mocap.yaml gives them: every repetition found with
    templates from either session, the jumping-jack template's one false alarm from 13_30
    on the arm circles, and leave one exercise out within the legs."""
    import yaml

    cfg = yaml.safe_load((ROOT / "config" / "cmu-mocap.yaml").read_text())["recordings"]
    cfg = {**cfg, "path": str(CMU / "amc"), "segments": str(CMU / "labels" /
                                                            "segments.csv")}
    reps = tmp_path / "reps.csv"
    recordings.repetitions_of_config(cfg, reps, segments_out=tmp_path / "segments.csv")
    recordings.ingest_of_config(cfg, reps, tmp_path / "in")
    tables = recordings.study_of_config(cfg, tmp_path / "in", tmp_path / "out",
                                        segments=tmp_path / "segments.csv")
    s = tables["summary"].set_index(["protocol", "templates_from"])
    assert s.loc[("own templates", "13_29"), "missed_pct"] == 0.0
    assert s.loc[("own templates", "13_30"), "missed_pct"] == 0.0
    moves = tables["unknown_movements"].set_index(["protocol", "templates_from",
                                                   "movement"])
    assert moves.loc[("own templates", "13_30", "ArmCircle"), "fired"] == "JumpJack 1"
    same = tables["unknown"][tables["unknown"].protocol == recordings.SAME_PART]
    assert set(same.left_out) == {"KneeRaise", "Squat", "all"}
