"""Rule live: the live-sessions study on the finished per-action study."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study.layout import ActionFiles
from wooedtw.study.live_sessions import run_files

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    files = {a: ActionFiles.from_named(snakemake.input, a) for a in snakemake.params.actions}
    p = snakemake.params
    run_files(files, p.out, p.mirror, p.session, p.monitor, p.onset_grid, p.spring_grid,
              study.say_progress, p.assess, tuple(p.turning) if p.turning else None, p.recursion,
              p.leave_one_out)
