"""Rule optimise_weights: CMA-ES joint weights of the fold (WOOE-DTW)."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.cma_weights(snakemake.input.dataset, snakemake.input.folds,
                      int(snakemake.wildcards.fold), snakemake.input.reference,
                      snakemake.output.weights, snakemake.output.history,
                      snakemake.params.cma, snakemake.params.recursion,
                      snakemake.params.diagonal_weight,
                      snakemake.params.get("features"),
                      snakemake.params.get("feature_settings"))
