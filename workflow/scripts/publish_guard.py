"""Rule publish_guard: refuse (one line) to replace published parts that another
configuration made, unless publish_overwrite is set."""

from pathlib import Path
from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study import publish

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    publish.check(snakemake.params.publish_dir, snakemake.params.parts,
                  snakemake.params.overwrite, snakemake.params.configfiles)
    Path(snakemake.output[0]).touch()
