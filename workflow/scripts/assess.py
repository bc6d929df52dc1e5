"""Rule assessment: correct vs incorrect repetitions on the finished per-action study."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.assess.evaluate import run_files

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0]):
    run_files("results", snakemake.params.actions, snakemake.params.out,
              snakemake.params.mirror, snakemake.params.settings, snakemake.params.axes,
              progress=study.say)
