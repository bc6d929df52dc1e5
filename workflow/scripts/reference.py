"""Rule reference: the fold's reference recording."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.choose_reference(snakemake.input.dataset, snakemake.input.folds,
                           int(snakemake.wildcards.fold), snakemake.output.reference,
                           snakemake.params.choice)
