# wooedtw: the Weight-Optimized Open-End DTW benchmark study.
# Per motor action: data (and, where segments come from a signal, its figure) -> folds -> per fold: reference, variance and CMA-ES weights,
# scores of the six methods -> aggregate, latency, figures; `snakemake --report` wraps up.
import os

from snakemake.utils import min_version

from wooedtw.study.config import validate_schema
from wooedtw.study.kernels import pinned_environment
from wooedtw.study.provenance import warn_once

min_version("8.0")


# the default config beside this file, whatever the working directory (--directory)
configfile: f"{workflow.basedir}/config/config.yaml"


validate_schema(config, f"{workflow.basedir}/workflow/schemas/config.schema.yaml")  # one line
# the exact versions the README's install uses: installed others are said in one line
LOCK = f"{workflow.basedir}/requirements/lock.txt"
warn_once(LOCK)
# every job's numpy on its baseline kernels: the same tables on every x86-64 CPU
os.environ.update(pinned_environment())


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/weights.smk"
include: "workflow/rules/scores.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/publish.smk"
include: "workflow/rules/live.smk"
include: "workflow/rules/assess.smk"
include: "workflow/rules/continuous.smk"
include: "workflow/rules/recordings.smk"
include: "workflow/rules/counting.smk"
include: "workflow/rules/provenance.smk"


rule all:
    input:
        expand(f"{RESULTS}/{{part}}/{RECORD}", part=PARTS),
        expand(f"{RESULTS}/{{action}}/summary.csv", action=ACTIONS),
        (expand(f"{RESULTS}/{{action}}/grid/summary.csv", action=ACTIONS) if ABLATION else []),
        expand(f"{RESULTS}/{{action}}/figures/{{figure}}.png", action=ACTIONS, figure=FIGURES),
        expand(f"{RESULTS}/{{action}}/figures/segments.png", action=SIGNAL_ACTIONS),
        (expand(f"{RESULTS}/{{action}}/figures/band_tempo.png", action=ACTIONS) if EXTENDED else []),
        [f"{RESULTS}/{LIVE}/summary.csv"] if SESSIONS else [],
        [f"{RESULTS}/{ASSESSED}/summary.csv"] if ASSESS else [],
        [f"{RESULTS}/{CONTINUOUS_NAME}/summary.csv"] if CONTINUOUS else [],
        [f"{RESULTS}/{RECORDINGS_NAME}/summary.csv"] if RECORDINGS else [],
        [f"{RESULTS}/{COUNTING_NAME}/summary.csv"] if COUNTING else [],
        ([f"{RESULTS}/{ASSESSED}/animations"] if ASSESS and config["assessment"]["animate"] else []),
