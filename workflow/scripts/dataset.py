"""Rule dataset: generate or ingest the recordings of one motor action."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.make_dataset(snakemake.params.source, snakemake.output.dataset)
