"""Rule segment_figure: the segment signal of a sample of recordings, segments shaded."""

from typing import TYPE_CHECKING

from wooedtw import study

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study.segment_figure(snakemake.input.dataset, snakemake.output.png, snakemake.output.csv,
                         snakemake.params.sample)
