"""A stream carries the root's height (any vector channel) by name next to the rotations."""

import io
import json
from dataclasses import replace

import numpy as np
import pytest

from wooedtw.data import synth
from wooedtw.data.channels import Channel, lift, rotation_channels
from wooedtw.live.stream import parse_frame, run_stream
from wooedtw.live.template import make_template
from wooedtw.live.templates_file import TemplateSet


@pytest.fixture(scope="module")
def squats_with_height():
    """Synthetic squats with a 'root height' channel: 950 mm standing, down with depth."""
    ds = synth.generate(synth.SquatConfig(n_subjects=3, n_recordings=6, seed=5))
    recs = []
    for r in ds.recordings:
        depth = 1 - np.cos(np.pi * np.clip(r.truth, 0, 1) * 2)  # 0 .. 2 .. 0
        h = np.column_stack([0 * depth, 0 * depth, 950 - 200 * depth])
        recs.append(replace(r, rotations=np.concatenate(
            [r.rotations, lift(h, 1000.0)[:, None]], axis=1)))
    names = ds.joint_names + ("root height",)
    return replace(ds, joint_names=names, recordings=tuple(recs), reflection=None,
                   channels=rotation_channels(ds.joint_names)
                   + (Channel("root height", "vector", 1000.0, "mm"),))


def test_a_frame_with_named_vectors_is_the_lifted_frame(squats_with_height):
    ds = squats_with_height
    chans = ds.channels
    frame = ds.recordings[0].rotations[40]
    h = np.array([0.0, 0.0, 820.0])
    line = json.dumps({"frame": frame[:-1].ravel().tolist(),
                       "vectors": {"root height": h.tolist()}})
    got = parse_frame(line, len(chans), 1, chans)
    np.testing.assert_allclose(got[:-1], frame[:-1])
    np.testing.assert_allclose(got[-1], lift(h, 1000.0))
    lost = parse_frame(json.dumps({"frame": frame[:-1].ravel().tolist(), "vectors": {}}),
                       len(chans), 2, chans)
    assert np.isnan(lost[-1]).all() and np.isfinite(lost[:-1]).all()  # a missing joint
    for bad, msg in [({"vectors": {"pelvis": [0, 0, 1]}}, "'pelvis' is no vector channel"),
                     ({"frame": [], "vectors": {"root height": [0, 0, 1]}},
                      "0 rotation values, expected 76"),
                     ({"frame": frame[:-1].ravel().tolist(), "vectors": {"root height": [1]}},
                      "vector 'root height' has 1 values, not 3"),
                     ({"frame": frame[:-1].ravel().tolist(), "vectors": [1, 2]},
                      "vectors must be an object")]:
        with pytest.raises(ValueError, match=msg):
            parse_frame(json.dumps(bad), len(chans), 3, chans)


def test_the_monitor_reads_the_same_stream_either_way(squats_with_height, tmp_path):
    ds = squats_with_height
    ids = [r.id for r in ds.recordings]
    t = make_template(ds, ids[0], np.ones(len(ds.joint_names)), ids[1:])
    path = tmp_path / "t.json"
    TemplateSet((t,)).save(path)
    stream = np.concatenate([np.repeat(ds.recordings[3].rotations[:1], 60, axis=0),
                             ds.recordings[3].rotations,
                             np.repeat(ds.recordings[3].rotations[-1:], 60, axis=0)])
    k = len(ds.joint_names) - 1
    scale = 1000.0
    heights = stream[:, k, 1:] / stream[:, k, :1] * scale  # lifted back (unclipped)
    plain = [json.dumps(f.ravel().tolist()) for f in stream]
    named = [json.dumps({"frame": f[:-1].ravel().tolist(),
                         "vectors": {"root height": h.tolist()}})
             for f, h in zip(stream, heights, strict=True)]
    outs = []
    for lines in (plain, named):
        out = io.StringIO()
        run_stream(TemplateSet.load(path).monitor(), lines, out)
        outs.append([json.loads(x) for x in out.getvalue().splitlines()])
    events = [[d for d in o if d.get("event") == "repetition"] for o in outs]
    assert events[0] and len(events[0]) == len(events[1])
    for a, b in zip(events[0], events[1], strict=True):
        assert a["first"] == b["first"] and a["last"] == b["last"]
    frames = [[d for d in o if "state" in d] for o in outs]
    assert frames[0] == frames[1]  # every frame's state, match and progress
    # a wrongly scaled height would not: the detector compares the height too
    wrong = [json.dumps({"frame": f[:-1].ravel().tolist(),
                         "vectors": {"root height": (h * 0.5).tolist()}})
             for f, h in zip(stream, heights, strict=True)]
    out = io.StringIO()
    run_stream(TemplateSet.load(path).monitor(), wrong, out)
    assert [json.loads(x) for x in out.getvalue().splitlines() if '"state"' in x] != frames[0]
