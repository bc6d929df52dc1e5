"""Rule continuous_levers: what each lever against movement no template is of gives on
the continuous sessions (`wooedtw.study.open_set_levers`)."""

from pathlib import Path
from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.data.files import atomic_write_csv
from wooedtw.study.layout import ActionFiles
from wooedtw.study.open_set_levers import run_files

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    p = snakemake.params
    files = {a: ActionFiles.from_named(snakemake.input, a) for a in p.actions}
    table = run_files(files, Path(snakemake.input.own) / "factors.csv", p.monitor,
                      progress=study.say_progress)
    atomic_write_csv(snakemake.output.levers, table)
    study.say(f"continuous_levers: {len(table)} rows into {snakemake.output.levers}")
