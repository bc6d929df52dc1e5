"""Turning pseudo-joints (derivative features on rotations): definition, causality, sign
invariance, and their place in a data set."""

import numpy as np
import pytest
from conftest import random_rotations, smooth_motion
from scipy.spatial.transform import Rotation

from wooedtw.data import synth
from wooedtw.data.features import turning, with_turning
from wooedtw.data.rotations import angle_deg, from_wxyz, to_wxyz


def test_turning_is_the_rotation_over_the_lag_scaled(rng):
    q = smooth_motion(rng, 40, 3)
    d = turning(q, lag=5, gain=2.0)
    for t in (0, 3, 5, 17, 39):
        rel = from_wxyz(q[max(t - 5, 0)]).inv() * from_wxyz(q[t])
        expect = Rotation.from_rotvec(rel.as_rotvec() * 2.0)
        assert np.allclose(np.abs(np.einsum("kc,kc->k", d[t], to_wxyz(expect))), 1, atol=1e-9)
    assert np.allclose(np.abs(d[0, :, 0]), 1)  # the first frame has not turned


def test_turning_is_causal_sign_invariant_and_bounded(rng):
    q = smooth_motion(rng, 30, 4)
    later = q.copy()
    later[20:] = random_rotations(rng, 10, 4)  # the future changes ...
    assert np.allclose(turning(q, 3, 4.0)[:20], turning(later, 3, 4.0)[:20])  # ... not the past
    flipped = q * np.where(rng.random((30, 4, 1)) < 0.5, -1.0, 1.0)
    a, b = turning(q, 3, 4.0), turning(flipped, 3, 4.0)
    assert np.allclose(np.abs(np.einsum("tkc,tkc->tk", a, b)), 1, atol=1e-9)
    wild = random_rotations(rng, 30, 4)
    assert angle_deg(turning(wild, 1, 50.0)).max() < 180.0
    held = np.repeat(q[:1], 12, axis=0)
    assert np.allclose(angle_deg(turning(held, 2, 4.0)), 0, atol=1e-6)
    with pytest.raises(ValueError, match="lag must be >= 1"):
        turning(q, 0, 1.0)


def test_with_turning_appends_a_pseudo_joint_per_joint():
    ds = synth.generate(synth.SquatConfig(n_subjects=2, n_recordings=2))
    out = with_turning(ds, lag_s=0.1, gain=4.0, joints=["l_shin", "r_shin"])
    assert out.joint_names == ds.joint_names + ("l_shin turning", "r_shin turning")
    r, r0 = out.recordings[0], ds.recordings[0]
    assert np.array_equal(r.rotations[:, :19], r0.rotations)
    lag = round(0.1 * r0.frame_rate)
    assert np.allclose(r.rotations[:, 19], turning(r0.rotations[:, [14]], lag, 4.0)[:, 0])
    with pytest.raises(ValueError, match="unknown joints"):
        with_turning(ds, joints=["tail"])


def test_a_data_set_source_can_ask_for_turning(tmp_path):
    from wooedtw import study

    src = {"source": "synthetic", "name": "squat", "synth": {"n_subjects": 2,
                                                             "n_recordings": 2},
           "features": {"turning": {"lag_s": 0.05}}}
    ds = study.make_dataset(src, tmp_path / "ds")
    assert len(ds.joint_names) == 38 and ds.joint_names[-1] == "r_foot turning"
    with pytest.raises(ValueError, match="features: unknown feature 'speed'"):
        study.make_dataset({**src, "features": {"speed": {}}}, tmp_path / "x")


def test_turning_stream_equals_the_batch_turning_frame_by_frame(rng):
    from wooedtw.data.features import TurningStream

    q = random_rotations(rng, 40, 3)
    q[5:] = q[:35] * 0.3 + q[5:]  # some smooth, some large turns
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    batch = turning(q, 4, 4.0)
    stream = TurningStream(4, 4.0)
    for t in range(len(q)):
        out = stream.push(q[t])
        assert out.shape == (6, 4)
        # equal up to the quaternion sign, which the cost ignores
        dots = np.abs(np.einsum("kc,kc->k", out[3:], batch[t]))
        np.testing.assert_allclose(dots, 1.0, atol=1e-9)
        np.testing.assert_allclose(np.abs(out[:3]), np.abs(q[t]), atol=1e-12)
