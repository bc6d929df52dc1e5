"""Rule references: the fold's k references (k-medoids of the training recordings)."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0]):
    study.choose_references(snakemake.input.dataset, snakemake.input.folds,
                            int(snakemake.wildcards.fold), snakemake.output.references)
