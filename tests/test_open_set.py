"""Rejecting movement no template is of: the whole-body cost against the spread of the
template's own executions (`wooedtw.live.open_set`)."""

import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from wooedtw.data.recording import Recording
from wooedtw.data.rotations import to_wxyz
from wooedtw.live import Monitor, MonitorConfig, Template
from wooedtw.live.open_set import body_cost, own_cost, own_costs, yardstick
from wooedtw.live.stream import replay

RATE = 50.0
N_REST, N_MOVE = 20, 60


def frames_of(deg: np.ndarray, swing: np.ndarray | None = None) -> np.ndarray:
    """(T, 3, 4): joint 0 turned by `deg` about x, joint 1 by half, joint 2 by `swing`
    about z (still where None)."""
    deg = np.asarray(deg, dtype=float)[:, None]
    out = np.tile([1.0, 0.0, 0.0, 0.0], (len(deg), 3, 1))
    out[:, 0] = to_wxyz(Rotation.from_euler("x", deg, degrees=True))
    out[:, 1] = to_wxyz(Rotation.from_euler("x", deg / 2, degrees=True))
    if swing is not None:
        out[:, 2] = to_wxyz(Rotation.from_euler("z", np.asarray(swing)[:, None],
                                                degrees=True))
    return out


def bump(peak: float, n_move: int = N_MOVE) -> np.ndarray:
    u = np.linspace(0, 1, n_move + 1)[:-1]
    return np.concatenate([np.zeros(N_REST), peak * np.sin(np.pi * u) ** 2, np.zeros(N_REST)])


SEGMENTS = np.concatenate([np.zeros(N_REST), np.repeat([1, 2, 3], N_MOVE // 3),
                           np.full(N_REST, 4)]).astype(int)


def execution(i: int, peak: float, n_move: int = N_MOVE) -> Recording:
    deg = bump(peak, n_move)
    seg = np.interp(np.linspace(0, len(SEGMENTS) - 1, len(deg)), np.arange(len(SEGMENTS)),
                    SEGMENTS).round().astype(int)
    return Recording(f"own_{i}", frames_of(deg), seg, "s1", RATE)


def make_template() -> Template:
    t = Template("bump", frames_of(bump(70.0)), SEGMENTS, tuple("abcde"),
                 ("j0", "j1", "j2"), np.ones(3), RATE)
    own = [execution(1, 62.0, 54), execution(2, 78.0, 66), execution(3, 66.0, 60)]
    return replace(t, own_costs=own_costs(t, own))


@pytest.fixture
def template() -> Template:
    return make_template()


def stream(deg: np.ndarray, swing: np.ndarray | None = None, before=40, after=40):
    pad = np.zeros(before), np.zeros(after)
    sw = None if swing is None else np.concatenate([pad[0], swing, pad[1]])
    return frames_of(np.concatenate([pad[0], deg, pad[1]]), sw)


def run(template, frames, reject_factor=3.0):
    mon = Monitor([template], MonitorConfig(reject_factor=reject_factor))
    results = [mon.push(f) for f in frames]
    mon.finish()
    return mon, results


def test_yardstick_is_the_largest_own_cost_times_its_step():
    assert yardstick([0.1, 0.4, 0.2]) == pytest.approx(0.4 * 0.4 / 0.2)
    assert np.isnan(yardstick([0.3])) and np.isnan(yardstick([]))  # no spread to judge by


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(1e-3, 10.0), min_size=2, max_size=12))
def test_yardstick_is_never_below_an_own_cost(costs):
    assert yardstick(costs) >= max(costs) * (1 - 1e-12)


def test_own_costs_are_zero_for_the_template_itself_and_grow_with_the_difference(template):
    same = Recording("copy", template.reference, template.segments, "s1", RATE)
    assert own_cost(template, same.rotations, same.segments) == pytest.approx(0.0, abs=1e-9)
    near, far = execution(8, 72.0), execution(9, 100.0)
    assert 0 < own_cost(template, near.rotations, near.segments) < own_cost(
        template, far.rotations, far.segments)
    assert own_costs(template, [same, near]) != own_costs(replace(
        template, reference_id="copy"), [same, near])  # its own reference is left out


def test_the_templates_own_kind_of_movement_is_counted(template):
    mon, _ = run(template, stream(bump(73.0, 58)))
    assert len(mon.events) == 1 and not mon.rejected
    assert mon.events[0].body_ratio <= 1.0 and not mon.events[0].rejected


def test_a_movement_of_other_channels_too_is_rejected_not_counted(template):
    # joint 0 and 1 do the template's bump, joint 2 swings wide (arm circles while the
    # legs move): the detector, weighing what moves in the template, follows it
    swing = 90.0 * np.sin(np.linspace(0, 2 * np.pi, len(bump(70.0))))
    mon, results = run(template, stream(bump(70.0), swing))
    assert not mon.events and len(mon.rejected) == 1
    ev = mon.rejected[0]
    assert ev.rejected and ev.body_ratio > 3.0
    said = [r for r in results if r.rejected is not None]
    assert len(said) == 1 and said[0].rejected is ev and said[0].event is None
    # with rejection off the same repetition is an event, everything else alike
    off, _ = run(template, stream(bump(70.0), swing), reject_factor=0.0)
    assert len(off.events) == 1 and not off.rejected
    assert (off.events[0].first, off.events[0].last) == (ev.first, ev.last)
    assert off.events[0].body_ratio == pytest.approx(ev.body_ratio)


def test_a_template_without_own_costs_rejects_nothing(template):
    swing = 90.0 * np.sin(np.linspace(0, 2 * np.pi, len(bump(70.0))))
    mon, _ = run(replace(template, own_costs=()), stream(bump(70.0), swing))
    assert len(mon.events) == 1 and np.isnan(mon.events[0].body_ratio)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(30.0, 110.0), st.integers(40, 90),
                          st.floats(0.0, 120.0)), min_size=1, max_size=4),
       st.sampled_from([1.0, 2.0, 3.0, 6.0]))
def test_rejection_only_takes_events_away(reps, factor):
    """Whatever the stream, the events with rejection and the rejected together are the
    events without it: the judgement changes what is counted, never what is followed."""
    parts = [np.zeros(30)]
    swings = [np.zeros(30)]
    for peak, n, sw in reps:
        d = bump(peak, n)
        parts += [d, np.zeros(30)]
        swings += [sw * np.sin(np.linspace(0, 2 * np.pi, len(d))), np.zeros(30)]
    frames = frames_of(np.concatenate(parts), np.concatenate(swings))
    template = make_template()
    on, _ = run(template, frames, factor)
    off, _ = run(template, frames, 0.0)
    got = sorted((e.first, e.last) for e in on.events + on.rejected)
    assert got == sorted((e.first, e.last) for e in off.events)
    assert all(e.body_ratio > factor for e in on.rejected)
    assert all(not e.body_ratio > factor for e in on.events)


def test_a_rejected_repetition_is_a_line_of_its_own_in_the_stream(template):
    swing = 90.0 * np.sin(np.linspace(0, 2 * np.pi, len(bump(70.0))))
    out = io.StringIO()
    replay(Monitor([template]), stream(bump(70.0), swing), "r1", out)
    lines = [json.loads(x) for x in out.getvalue().splitlines()]
    assert [x["event"] for x in lines if "event" in x] == ["rejected"]
    assert all(x.get("recording") == "r1" for x in lines)


def test_own_costs_go_through_a_templates_file_and_bad_ones_are_refused(template):
    d = template.as_dict()
    back = Template.from_dict(d, template.joint_names, "t.json")
    assert back.own_costs == template.own_costs
    assert "own_costs" not in replace(template, own_costs=()).as_dict()
    for bad in ([-0.1], [float("nan")], ["x"]):
        with pytest.raises(ValueError, match="own_costs"):
            replace(template, own_costs=tuple(bad))
    with pytest.raises(ValueError, match="own_costs"):
        Template.from_dict({**d, "own_costs": [True]}, template.joint_names, "t.json")


def test_body_cost_is_the_uniform_dtw_cost(template):
    x = frames_of(bump(60.0, 50))
    assert body_cost(x, template.reference) > 0
    assert body_cost(template.reference, template.reference) == pytest.approx(0, abs=1e-12)


def test_reject_factor_is_checked():
    with pytest.raises(ValueError, match="reject_factor"):
        MonitorConfig(reject_factor=-1).validated()


PHYSIO = Path(__file__).resolve().parents[2] / "shared" / "data" / "physio-imu"


@pytest.mark.slow
@pytest.mark.skipif(not PHYSIO.is_dir(), reason="../shared/data/physio-imu is absent")
def test_the_levers_monitor_rule_is_the_monitors_own_on_real_sessions():
    """`open_set_levers` judges the events of one run afterwards; its row of the monitor's
    rule at factor c is what a monitor with `reject_factor` c gives (two subjects, three
    exercises of the physiotherapy sessions, both protocols)."""
    from wooedtw.data.imu import ImuRepresentation
    from wooedtw.data.readers.physio_imu import action_name, is_annotated, read_exercise
    from wooedtw.study import open_set_levers, physio_sessions

    rep = ImuRepresentation(channels=("acc", "gyr", "mag"))
    full, sessions = {}, []
    for e in (1, 2, 7):
        _, tm, ss = read_exercise(PHYSIO, e, rep, subjects=(1, 2), found=2)
        full[action_name(e)] = tm
        sessions += ss
    annotated = {a: tm.subset([r.id for r in tm if is_annotated(r)]) for a, tm in full.items()}
    factors = pd.DataFrame([{"subject": s, "onset_factor_correct": 0.5,
                             "onset_factor_too fast": 0.3, "onset_factor_low amplitude": 0.3}
                            for s in ("s1", "s2")])
    events, calib, results = open_set_levers.features(annotated, full, sessions, factors)
    table = open_set_levers.lever_table(events, calib, results)
    row = table[(table.lever == "own spread, whole body") & (table.parameter == 3.0)].iloc[0]
    got = {True: [], False: []}
    for s in ("s1", "s2"):
        mine = [replace(t, onset_factor={"correct": 0.5}.get(t.execution, 0.3))
                for t in physio_sessions.own_templates(annotated, s, executions=full)]
        for ps in (p for p in sessions if p.subject == s):
            for known in (True, False):
                use = mine if known else [t for t in mine if t.action != ps.action]
                mon = Monitor(use, MonitorConfig(reject_factor=3.0))
                got[known].append(physio_sessions.run_session(mon, ps))
    own = physio_sessions.figures(got[True])
    loeo = physio_sessions.figures(got[False], known=False)
    assert row.missed_pct == pytest.approx(own["missed_pct"])
    assert row.f1 == pytest.approx(own["f1"])
    assert row.leave_one_out_false_alarms == loeo["false_alarms"]
    none = table[table.lever == "none"].iloc[0]
    assert none.leave_one_out_false_alarms > row.leave_one_out_false_alarms
