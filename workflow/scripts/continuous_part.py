"""Rule continuous_part: one part of the continuous sessions study (own templates,
population or SPRING), its tables into a folder of its own."""

from pathlib import Path
from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.data.files import folder_in_place
from wooedtw.study.layout import ActionFiles
from wooedtw.study.physio_sessions import run_part, write_part

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    p = snakemake.params
    part = snakemake.wildcards.part
    files = {a: ActionFiles.from_named(snakemake.input, a) for a in p.actions}
    with folder_in_place(Path(snakemake.output.part)) as tmp:
        tables = run_part(files, part, p.monitor, p.onset_grid, p.spring_grid, p.recursion,
                          progress=study.say_progress, unknown_alarms=p.unknown_alarm_weight,
                          timeline=tmp if part == "own" else None,
                          spread_exponents=p.spread_exponents)
        write_part(tables, tmp)
