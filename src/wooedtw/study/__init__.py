"""The benchmark study: folds, the methods and their scores (`scoring`), joint weights of
each fold (fit by `wooedtw.fitting.weights`: variance, CMA-ES), latency, figures, the quality regression (`regress`), the
band on other tempos (`tempo`), and the stages as functions of files (`stages`) that the
workflow's rules and the CLI call; the stages are importable from here too
(``from wooedtw import study; study.score(...)``)."""

from .stages import (
    aggregate,
    band_tempo,
    choose_reference,
    cma_weights,
    compare_runs,
    figures,
    latency,
    log_to,
    make_dataset,
    make_folds,
    make_physio,
    read_folds,
    read_json,
    read_weights,
    run_in_memory,
    say,
    score,
    segment_figure,
    variance_weights,
    write_json,
)

__all__ = [
    "aggregate",
    "band_tempo",
    "choose_reference",
    "cma_weights",
    "compare_runs",
    "figures",
    "latency",
    "log_to",
    "make_dataset",
    "make_folds",
    "make_physio",
    "read_folds",
    "read_json",
    "read_weights",
    "run_in_memory",
    "say",
    "score",
    "segment_figure",
    "variance_weights",
    "write_json",
]
