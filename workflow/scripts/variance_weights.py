"""Rule variance_weights: the variance baseline of the fold."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.variance_weights(snakemake.input.dataset, snakemake.input.folds,
                           int(snakemake.wildcards.fold), snakemake.output.weights)
