"""Rule continuous: the monitor on real continuous sessions, the anchor's protocols."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.continuous import run_files
from wooedtw.study.layout import ActionFiles

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    p = snakemake.params
    files = {a: ActionFiles.from_named(snakemake.input, a) for a in p.actions}
    run_files(files, p.out, p.monitor, p.onset_grid, p.spring_grid, p.recursion,
              progress=study.say, unknown_alarms=p.unknown_alarm_weight)
