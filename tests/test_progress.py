"""A long step's progress inside a workflow rule: every line in the rule's log, and now
and then one on the console, after the job's name."""

import io
import sys

from wooedtw import _messages, study


def test_progress_lines_reach_the_log_and_the_console(tmp_path, monkeypatch):
    console = io.StringIO()
    monkeypatch.setattr(sys, "stderr", console)
    log = tmp_path / "logs" / "optimise_weights" / "squat" / "fold-0.log"
    with study.log_to(log, "optimise_weights"):
        study.say("a warning: the log only")
        study.say_progress("cma: iteration 1/300")
        study.say_progress("cma: iteration 10/300")  # within CONSOLE_SECONDS: the log only
    assert log.read_text().splitlines() == ["a warning: the log only",
                                            "cma: iteration 1/300", "cma: iteration 10/300"]
    assert console.getvalue() == "optimise_weights squat/fold-0: cma: iteration 1/300\n"
    study.say_progress("after the rule")  # the console is stderr again: once
    assert console.getvalue().endswith("fold-0: cma: iteration 1/300\nafter the rule\n")


def test_a_quiet_spell_lets_the_next_line_through(tmp_path, monkeypatch):
    console = io.StringIO()
    monkeypatch.setattr(sys, "stderr", console)
    monkeypatch.setattr(_messages, "CONSOLE_SECONDS", 0.0)
    with study.log_to(tmp_path / "dataset" / "squat.log", "dataset"):
        show = _messages.progress("ingest")
        for done in range(1, 21):
            show(done, 20)
    assert console.getvalue().splitlines() == ["dataset squat: ingest: 10/20",
                                               "dataset squat: ingest: 20/20"]


def test_cma_iterations_of_a_fold_reach_the_console(tmp_path, monkeypatch):
    from wooedtw.data import synth
    from wooedtw.data.recording import save

    save(synth.generate(synth.SquatConfig(n_subjects=4, n_recordings=6, seed=3)),
         tmp_path / "dataset")
    study.make_folds(tmp_path / "dataset", tmp_path / "folds.csv", 2, 1)
    study.choose_reference(tmp_path / "dataset", tmp_path / "folds.csv", 0,
                           tmp_path / "ref.json")
    console = io.StringIO()
    monkeypatch.setattr(sys, "stderr", console)
    monkeypatch.setattr(_messages, "CONSOLE_SECONDS", 0.0)
    with study.log_to(tmp_path / "optimise_weights" / "squat" / "fold-0.log",
                      "optimise_weights"):
        study.cma_weights(tmp_path / "dataset", tmp_path / "folds.csv", 0,
                          tmp_path / "ref.json", tmp_path / "w.json",
                          settings={"iterations": 10, "popsize": 4, "parents": 2})
    lines = console.getvalue().splitlines()
    assert [line.split(" best")[0] for line in lines] == [
        "optimise_weights squat/fold-0: fold 0 cma: iteration 1/10",
        "optimise_weights squat/fold-0: fold 0 cma: iteration 10/10"]
