"""Rule recordings_repetitions: the repetitions inside the configured labelled segments."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.recordings import repetitions_of_config

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    repetitions_of_config(snakemake.params.recordings, snakemake.output.annotations,
                          say=study.say, segments_out=snakemake.output.segments)
