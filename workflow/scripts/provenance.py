"""Rule provenance: the record of what made a results folder (wooedtw.study.provenance)."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study import provenance

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    params = snakemake.params
    provenance.write(snakemake.output.record, params.repo, params.lock,
                     {"part": snakemake.wildcards.part, "configfiles": params.configfiles})
