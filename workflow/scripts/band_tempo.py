"""Rule band_tempo: the online band on faster and slower inputs, every fold."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.band_tempo(snakemake.input.dataset, snakemake.input.folds,
                     snakemake.input.references, snakemake.input.cma,
                     snakemake.input.cma_plain, snakemake.output.scores,
                     snakemake.output.png, snakemake.output.csv, snakemake.params.band,
                     fractions=snakemake.params.fractions)
