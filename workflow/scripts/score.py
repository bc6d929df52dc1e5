"""Rule score: quality of every method on the fold's test recordings."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.score(snakemake.input.dataset, snakemake.input.folds,
                int(snakemake.wildcards.fold), snakemake.input.reference,
                snakemake.input.variance, snakemake.input.cma, snakemake.output.scores,
                snakemake.params.fractions, snakemake.params.diagonal_weight,
                snakemake.params.methods,
                {r: snakemake.input[f"cma_{r}"] for r in snakemake.params.grid_cma},
                snakemake.params.extensions,
                snakemake.output.grid[0] if snakemake.output.get("grid") else None)
