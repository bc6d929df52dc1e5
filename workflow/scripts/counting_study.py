"""Rule counting_study: repetition counts of camera-pose videos, every protocol."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.counting import study_of_config

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    study_of_config(snakemake.params.counting, snakemake.params.out, progress=study.say_progress)
