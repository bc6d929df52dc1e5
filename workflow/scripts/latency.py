"""Rule latency: per-frame update and backtrace times."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.latency(snakemake.input.dataset, snakemake.input.folds, snakemake.params.fold,
                  snakemake.input.reference, snakemake.output.latency,
                  snakemake.input.weights, snakemake.params.repeats,
                  snakemake.params.reference_lengths)
