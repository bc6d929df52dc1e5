"""The monitor's parts one at a time: rest, detection, following (`wooedtw.live.rest`,
`detector`, `follower`), on a small movement whose truth is known."""

import numpy as np
import pytest

from wooedtw.data.rotations import to_wxyz
from wooedtw.live import MonitorConfig, Template
from wooedtw.live.detector import Detector, variants_of
from wooedtw.live.follower import Follower
from wooedtw.live.rest import FrameBuffers, RestTracker
from wooedtw.live.template import relative

RATE = 50.0


def bend(deg: np.ndarray, k: int = 3) -> np.ndarray:
    """Frames (T, k, 4): joint 0 turned by `deg` about x, joint 1 by half, the rest still."""
    from scipy.spatial.transform import Rotation

    deg = np.asarray(deg, dtype=float)[:, None]
    out = np.tile([1.0, 0.0, 0.0, 0.0], (len(deg), k, 1))
    out[:, 0] = to_wxyz(Rotation.from_euler("x", deg, degrees=True))
    out[:, 1] = to_wxyz(Rotation.from_euler("x", deg / 2, degrees=True))
    return out


def movement(n_rest=20, n_move=60, peak=70.0) -> tuple[np.ndarray, np.ndarray]:
    """A repetition: rest, down and up (a smooth bump), rest; and its five segments."""
    u = np.linspace(0, 1, n_move + 1)[:-1]  # back near rest, not at it: no tie with rest
    deg = np.concatenate([np.zeros(n_rest), peak * np.sin(np.pi * u) ** 2, np.zeros(n_rest)])
    seg = np.concatenate([np.zeros(n_rest), np.repeat([1, 2, 3], n_move // 3),
                          np.full(n_rest, 4)]).astype(int)
    return bend(deg), seg


@pytest.fixture
def template():
    ref, seg = movement()
    return Template("bump", ref, seg, tuple("abcde"), ("j0", "j1", "j2"), np.ones(3), RATE)


def test_rest_is_the_mean_of_the_calibration_and_held_joints_are_marked():
    rest = RestTracker(3, calibration_frames=10, still_frames=5)
    pose = bend(np.full(10, 20.0))
    pose[3, 2] = np.nan  # one joint not measured in one frame
    oks = [rest.calibrate(f)[0] for f in pose]
    assert rest.calibrated and not oks[3][2] and all(o.all() for i, o in enumerate(oks) if i != 3)
    assert rest.relate(pose[0]) == 0
    np.testing.assert_allclose(np.abs(rest.relative_frame[:, 0]), 1.0, atol=1e-12)
    g = pose[0].copy()
    g[1] = 0.0  # zero length: unmeasured, held at its last value
    held = rest.relative_frame[1].copy()
    assert rest.relate(g) == 1 and list(rest.seen) == [True, False, True]
    np.testing.assert_array_equal(rest.relative_frame[1], held)


def test_rest_renews_after_still_frames_and_not_while_moving():
    rest = RestTracker(3, calibration_frames=5, still_frames=4)
    for f in bend(np.zeros(5)):
        rest.calibrate(f)
    before = rest.rest_conj.copy()
    for f in bend(np.linspace(0, 40, 6)):  # moving: never four calm frames in a row
        rest.learn(f, calm=False)
    np.testing.assert_array_equal(rest.rest_conj, before)
    new = bend(np.full(5, 40.0))
    for f in new:  # held still: the fourth calm frame after the first makes it the rest
        rest.learn(f, calm=True)
    assert rest.relate(new[0]) == 0
    np.testing.assert_allclose(np.abs(rest.relative_frame[:, 0]), 1.0, atol=1e-12)


def test_buffers_hold_a_missing_frame_and_return_the_recent_ones():
    buf = FrameBuffers(6, 3)
    frames = bend(np.arange(8.0))
    for t in range(5):
        buf.put(t, frames[t], frames[t])
    buf.hold(5)
    np.testing.assert_array_equal(buf.absolute[5], frames[4])
    buf.put(6, frames[6], frames[6])
    np.testing.assert_array_equal(buf.recent(0, 6), np.stack(
        [frames[1], frames[2], frames[3], frames[4], frames[4], frames[6]]))


def stream_of(template, before=40, after=40):
    rest = np.repeat(template.reference[:1], before, axis=0)
    return np.concatenate([rest, template.reference, np.repeat(template.reference[-1:],
                                                                 after, axis=0)])


def test_detector_fires_once_the_movement_is_under_way_and_finds_its_start(template):
    det = Detector(variants_of([template]), onset=0.3, onset_factor=0.5)
    rel = relative(template.rest, stream_of(template))
    fired = None
    for t, f in enumerate(rel):
        if det.step(np.ascontiguousarray(f), t) >= 0:
            fired = t
            break
    moving = 40 + 20  # the stream frame where the movement begins
    assert fired is not None and moving < fired <= 40 + int(det.first_frames[0]) + 2
    # the start is read from where the match reached the onset frame, less the template
    # frames before it: never after the movement began (the trimmed event corrects it)
    sp = det.spring
    assert det.onset_start(0) == sp.reached(0, int(sp.best_frame[0])) - det.first_frames[0]
    assert det.onset_start(0) <= moving
    det.forget(fired)
    for t in range(fired + 1, fired + 4):
        assert det.step(np.ascontiguousarray(rel[t]), t) == -1  # its path was dropped


def test_follower_ends_the_repetition_with_its_frames(template):
    cfg = MonitorConfig()
    variants = variants_of([template])
    det = Detector(variants, cfg.onset, cfg.onset_factor)
    buf = FrameBuffers(400, 3)
    fol = Follower(variants, det, buf, RATE, cfg)
    stream = stream_of(template)
    rel = relative(template.rest, stream)
    begun = None
    for t in range(len(stream)):
        buf.put(t, stream[t], rel[t])
        chosen = det.step(np.ascontiguousarray(rel[t]), t)
        if fol.active is None and chosen >= 0 and begun is None:
            begun = t
            fol.begin(chosen, det.onset_start(chosen), t, t)
            continue
        if fol.active is not None:
            res = fol.step(t, calm=bool(np.allclose(stream[t], stream[t - 1])))
            if fol.outcome == "ended":
                break
    assert fol.outcome == "ended"
    ev = res.event
    assert abs(ev.first - 40) <= 3 and 40 + 100 <= ev.last <= 40 + 100 + cfg.settle_s * RATE + 2
    assert ev.segment_frames["c"]["input"] == ev.segment_frames["c"]["reference"] == 20
    assert len(ev.reference_frames) == ev.last - ev.first + 1


def test_follower_calls_a_halt_before_the_peak_a_stall(template):
    cfg = MonitorConfig()
    variants = variants_of([template])
    # held at template frame 35, short of 0.9 of the way to the peak (frame 49)
    det = Detector(variants, cfg.onset, cfg.onset_factor, stall_share=0.9)
    buf = FrameBuffers(400, 3)
    fol = Follower(variants, det, buf, RATE, cfg)
    ref = template.reference
    stream = np.concatenate([np.repeat(ref[:1], 40, axis=0), ref[:36],
                             np.repeat(ref[35:36], 60, axis=0)])
    rel = relative(template.rest, stream)
    outcomes = []
    for t in range(len(stream)):
        buf.put(t, stream[t], rel[t])
        chosen = det.step(np.ascontiguousarray(rel[t]), t)
        if fol.active is None and chosen >= 0 and not outcomes:
            fol.begin(chosen, det.onset_start(chosen), t, t)
            outcomes.append("begun")
        elif fol.active is not None:
            fol.step(t, calm=t >= 40 + 36)
            if fol.outcome:
                outcomes.append(fol.outcome)
                break
    assert outcomes == ["begun", "stalled"]
    assert fol.still_since == 40 + 36


def test_a_stream_that_starts_without_a_person_is_followed_once_one_appears(template):
    """Frames missing before any was seen (a camera with nobody in view yet), then a
    repetition already under way: a follower replaying from the missing frames meets the
    identity there, never a zero quaternion (it did: 'has a zero-length quaternion')."""
    from dataclasses import replace

    from wooedtw.live.monitor import Monitor

    t = replace(template, rest_relative=False)  # compared as it comes, as IMU and pose
    moving = t.reference[int(np.argmax(t.segments == 1)):]  # from where it leaves rest
    frames = np.concatenate([np.full((30,) + moving.shape[1:], np.nan), moving,
                             np.repeat(moving[-1:], 60, axis=0)])
    mon = Monitor([t])
    states = [mon.push(f).state for f in frames]
    assert states[:30] == ["missing"] * 30
    assert len(mon.events) == 1
