"""Rule figures: every figure of one motor action (PNG + CSV)."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.figures(snakemake.input.dataset, snakemake.input.folds, snakemake.input.scores,
                  snakemake.input.cma, snakemake.input.variance, snakemake.input.histories,
                  snakemake.input.latency, snakemake.input.reference,
                  snakemake.params.outdir, snakemake.params.example_fraction)
