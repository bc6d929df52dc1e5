"""Rule live: the live-sessions study on the finished per-action study."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.live.evaluate import run_files

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0]):
    run_files("results", snakemake.params.actions, snakemake.params.out, snakemake.params.mirror,
              snakemake.params.session, snakemake.params.monitor, progress=study.say,
              assess=snakemake.params.assess,
              turning=tuple(snakemake.params.turning) if snakemake.params.turning else None)
