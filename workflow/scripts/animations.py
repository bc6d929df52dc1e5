"""Rule animations: GIFs of a few assessed recordings beside their reference."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.animate import animate_sample

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    animate_sample(snakemake.params.results, snakemake.params.assessed, snakemake.output[0],
                   snakemake.params.per_action, snakemake.params.uiprmd,
                   progress=study.say_progress)
