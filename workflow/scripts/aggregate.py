"""Rule aggregate: mean and spread over folds, and all scores in one table."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    seeds = {int(name.split("_")[1]): list(files)
             for name, files in snakemake.input.items() if name.startswith("seed_")}
    study.aggregate(snakemake.input.scores, snakemake.output.summary,
                    snakemake.output.scores, snakemake.output.paired,
                    snakemake.output.headline, seeds, snakemake.output.get("seeds"),
                    snakemake.params.get("first_seed", 1))
