"""Rule assessment: correct vs incorrect repetitions on the finished per-action study."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.assessment import run_files
from wooedtw.study.layout import ActionFiles

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    files = {a: ActionFiles.from_named(snakemake.input, a) for a in snakemake.params.actions}
    run_files(files, snakemake.params.out, snakemake.params.mirror, snakemake.params.settings,
              snakemake.params.axes, progress=study.say_progress)
