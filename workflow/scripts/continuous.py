"""Rule continuous: the continuous sessions study's tables from its parts (the jobs of
rule continuous_part), as one job would write them, and the timeline figure."""

import shutil
from pathlib import Path
from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.data.files import atomic_write
from wooedtw.study.physio_sessions import combine, read_part

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

with study.log_to(snakemake.log[0], snakemake.rule):
    parts = [read_part(folder) for folder in snakemake.input.parts]
    combine(parts, snakemake.params.out)
    own = Path(next(f for f in snakemake.input.parts if Path(f).name == "own"))
    figures = Path(snakemake.params.out) / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    for name in ("timeline.png", "timeline.csv"):
        atomic_write(figures / name, lambda tmp, name=name: shutil.copyfile(own / name, tmp),
                     Path(name).suffix)
    study.say(f"continuous: {len(parts)} parts combined into {snakemake.params.out}")
