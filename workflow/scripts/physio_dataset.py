"""Rule physio_dataset: one exercise of the physiotherapy data set (executions, templates,
sessions with truth)."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.make_physio(snakemake.params.source, snakemake.output.dataset,
                      snakemake.output.templates, snakemake.output.sessions)
