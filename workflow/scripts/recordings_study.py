"""Rule recordings_study: templates from named recordings on the other sessions."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.recordings import study_of_config

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study_of_config(snakemake.params.recordings, snakemake.input.recordings,
                    snakemake.params.out, progress=study.say_progress,
                    segments=snakemake.input.segments[0] if snakemake.input.segments
                    else None)
