"""Per-template onset factors from a person's own spread (`wooedtw.live.spread`): the
sibling ratio against a plain detector run, the spread's normalisation and clipping, and
the leave-one-subject-out choice of its exponent."""

from dataclasses import replace

import numpy as np
import pytest
from test_imu import bump_session, physio_session

from wooedtw.data.channels import Channel, lift
from wooedtw.live import MonitorConfig, Template
from wooedtw.live.spread import BOUNDS, best_ratio, sibling_ratios, spreads, with_spread
from wooedtw.study import physio_sessions

CHANNELS = (Channel("acc", "vector", 19.62), Channel("gyr", "vector", 19.62))


def bump(height: float, kind: str = "correct", action: str = "raise", rid: str = "t"):
    """A template of one raise of the given height (the bump sessions' shape)."""
    t = np.linspace(0, np.pi, 60)
    one = np.zeros((60, 2, 3))
    one[:, 0, 0] = height * np.sin(t) ** 2
    one[:, 1, 2] = 1.5 * np.sin(2 * t)
    seg = np.minimum(np.arange(60) * 5 // 60, 4)
    return Template(action, lift(one + [0, 0, 9.8], 19.62), seg, tuple("abcde"),
                    ("acc", "gyr"), np.ones(2), 25.0, rid, rest_relative=False,
                    channels=CHANNELS, execution=kind)


def test_a_copy_matches_at_no_cost_and_a_smaller_raise_further_away():
    onset = MonitorConfig().onset
    t = bump(8.0)
    assert best_ratio(t, t.reference, onset) == pytest.approx(0.0, abs=1e-6)
    ratios = [best_ratio(t, bump(h).reference, onset) for h in (7.0, 6.0, 4.0)]
    assert 0 < ratios[0] < ratios[1] < ratios[2] < 1  # smaller raises: nearer standing still


def test_siblings_are_the_other_templates_of_the_same_action_and_type():
    ts = [bump(8.0, rid="a"), bump(7.0, rid="b"), bump(5.0, rid="c"),
          bump(8.0, "too fast", rid="d"), bump(8.0, action="other", rid="e")]
    r = sibling_ratios(ts, MonitorConfig().onset)
    onset = MonitorConfig().onset
    assert r[0] == pytest.approx(max(best_ratio(ts[0], ts[k].reference, onset)
                                     for k in (1, 2)))
    assert np.isnan(r[3]) and np.isnan(r[4])  # no sibling: no ratio
    assert r[2] > r[0]  # the lowest raise is furthest from the others


def test_spreads_are_ratios_over_their_types_median_clipped():
    ts = [bump(8.0, rid=str(k)) for k in range(4)] + [bump(8.0, "too fast", rid="f")]
    got = spreads(ts, np.array([0.1, 0.2, 0.4, 1.0, np.nan]))
    median = np.median([0.1, 0.2, 0.4, 1.0])
    assert got[:3] == pytest.approx([max(0.1 / median, BOUNDS[0]), 0.2 / median,
                                     0.4 / median])
    assert got[3] == BOUNDS[1] and got[4] == 1.0
    factors = with_spread(ts, [0.2] * 5, got, 0.5)
    assert [t.onset_factor for t in factors] == pytest.approx(0.2 * np.sqrt(got))
    assert [t.onset_factor for t in with_spread(ts, [0.2] * 5, got, 0.0)] == [0.2] * 5
    with pytest.raises(ValueError, match="exponent"):
        with_spread(ts, [0.2] * 5, got, -1.0)
    with pytest.raises(ValueError, match="ratios: expected 5"):
        spreads(ts, np.ones(3))


def test_the_spread_exponent_is_chosen_on_the_training_subjects():
    """With exponents, each fold's factors carry the exponent chosen on the other
    subjects; with the exponent 0 alone, every figure is the plain protocol's."""
    sessions, templates = [], {}
    for i, s in enumerate(("s1", "s2", "s3")):
        frames, notes, template = bump_session(n_reps=3, gap=15,
                                               rng=np.random.default_rng(10 + i))
        sessions.append(physio_session(frames, notes, template, s, "raise"))
        templates[s] = [replace(template, reference_id=f"{s}_a"),
                        replace(template, reference_id=f"{s}_b")]
    spread = {t.reference_id: x for ts in templates.values()
              for t, x in zip(ts, (0.5, 2.0), strict=True)}

    def own(subject, exercise):
        return templates[subject]

    grid = (0.3, 0.5)
    plain = physio_sessions.loso(sessions, own, grid)
    zero = physio_sessions.loso(sessions, own, grid, spread=spread, exponents=(0.0,))
    assert zero[0] == {**plain[0], "us_per_frame_median": zero[0]["us_per_frame_median"]}
    assert zero[2] == {s: {**f, "exponent": 0.0} for s, f in plain[2].items()}
    fig, _, chosen = physio_sessions.loso(sessions, own, grid, spread=spread,
                                     exponents=(0.0, 1.0))
    assert all(f["exponent"] in (0.0, 1.0) for f in chosen.values())
    assert fig["executions"] == plain[0]["executions"]
