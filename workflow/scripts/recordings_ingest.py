"""Rule recordings_ingest: the configured recordings cut into executions and sessions."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.recordings import ingest_of_config

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    ingest_of_config(snakemake.params.recordings, snakemake.input.annotations,
                     snakemake.output.recordings, say=study.say)
