"""The benchmark study: folds, the methods and their scores (`scoring`), joint weights of
each fold (fit by `wooedtw.fitting.weights`: variance, CMA-ES), latency, figures, the
quality regression (`regress`), the band on other tempos (`tempo`), and the stages as
functions of files that the workflow's rules and the CLI call, a module by purpose: the
data sets (`sources`), what each fold trains (`training`: folds, reference, weights),
what is measured of it (`measures`: scores, their summary, latency), the figures of an
action (`action_figures`), whole runs (`runs`: in memory, two compared) and a rule's log
(`rule_log`). Each stage reads its inputs, makes one call into the library and writes its
outputs atomically; a bad input raises ValueError naming the file and the problem. The
stages are importable from here too (``from wooedtw import study; study.score(...)``)."""

from .._messages import say, say_progress
from .action_figures import figures, segment_figure
from .layout import read_folds, read_json, read_weights
from .measures import aggregate, latency, score
from .rule_log import log_to
from .runs import compare_runs, run_in_memory
from .sources import make_dataset, make_physio
from .tempo import band_tempo
from .training import choose_reference, cma_weights, make_folds, variance_weights, write_json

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
    "say_progress",
    "score",
    "segment_figure",
    "variance_weights",
    "write_json",
]
