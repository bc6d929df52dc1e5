"""The live-sessions study (`wooedtw.study.live_sessions`) in the physiotherapy study's
figures, and with each movement left out (`session_study(leave_one_out=True)`)."""

import numpy as np
import pandas as pd
import pytest


def _two_actions():
    """Two synthetic squat data sets of the same four subjects (one deep, one half as
    deep: confusable on purpose), two folds by subject, a template per action and fold
    from a training subject's first recording."""
    from wooedtw.data.synth import SquatConfig, generate
    from wooedtw.live.template import make_template

    sets = {"deep": generate(SquatConfig(n_subjects=4, n_recordings=8, seed=1)),
            "half": generate(SquatConfig(n_subjects=4, n_recordings=8, seed=2,
                                         knee_deg=70.0, hip_deg=50.0))}
    datasets, folds, templates = {}, {}, {}
    for a, ds in sets.items():
        ds = ds.renamed(a)
        subjects = sorted(set(ds.subjects))
        table = pd.DataFrame([{"recording": r.id, "subject": r.subject,
                               "fold": subjects.index(r.subject) % 2} for r in ds])
        for f in (0, 1):
            train = table[table.fold != f].recording.tolist()
            templates[a, f] = make_template(ds, train[0], np.ones(len(ds.joint_names)),
                                            train[1:], action=a)
        datasets[a], folds[a] = ds, table
    return datasets, folds, templates


def test_live_sessions_leave_one_movement_out_and_the_physio_figures(monkeypatch):
    """The stitched sessions in the physiotherapy study's figures, and each movement left
    out: its repetitions stay in the test sessions, while nothing of it enters a
    template, the classifier or the sessions the onset factors are chosen on."""
    from wooedtw.data.sessions import SessionConfig
    from wooedtw.study import live_sessions

    datasets, folds, templates = _two_actions()
    chosen_on = []
    real = live_sessions.threshold_key

    def spy(mine, factors, sessions, *args, **kwargs):
        chosen_on.append(({t.action for t in mine}, [set(s.actions) for s in sessions]))
        return real(mine, factors, sessions, *args, **kwargs)

    monkeypatch.setattr(live_sessions, "threshold_key", spy)
    tables, _ = live_sessions.session_study(datasets, folds, templates,
                                            SessionConfig(sets_per_action=1), grid=(0.5,),
                                            leave_one_out=True)
    for kept, trained in chosen_on:
        assert all(t == kept for t in trained)  # training sessions of the kept actions
    assert {frozenset(k) for k, _ in chosen_on} == {frozenset({"deep", "half"}),
                                                    frozenset({"deep"}),
                                                    frozenset({"half"})}
    fig = tables["protocols"].set_index("protocol")
    own, summary = fig.loc["population"], tables["summary"].iloc[0]
    assert own.missed_pct == pytest.approx(100 * (1 - summary.recall))
    assert own.executions == summary.repetitions
    assert np.isnan(own.exercise_type_accuracy_pct)
    unknown = tables["unknown"].set_index("left_out")
    assert list(unknown.index) == ["deep", "half", "all"]
    # every subject holds both movements: each repetition is left out once
    assert unknown.loc["all", "executions"] == unknown.executions.iloc[:2].sum() == \
        summary.repetitions
    loo = fig.loc["leave one movement out"]
    assert loo.false_alarms_per_execution == pytest.approx(
        unknown.loc["all", "false_alarms_per_execution"])
    assert loo.left_out_executions == summary.repetitions
