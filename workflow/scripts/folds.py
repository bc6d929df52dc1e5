"""Rule folds: subject-grouped k-fold split."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.make_folds(snakemake.input.dataset, snakemake.output.folds, snakemake.params.n,
                     snakemake.params.seed)
