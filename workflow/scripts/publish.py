"""Rules publish_*: copy one part's tables and figures into the publish folder, stamped
with the fingerprint of the configuration that made them."""

from typing import TYPE_CHECKING

from wooedtw import study
from wooedtw.study import publish

if TYPE_CHECKING:  # injected by Snakemake at run time
    from snakemake.script import snakemake

part = snakemake.params.part
with study.log_to(snakemake.log[0], snakemake.rule):
    publish.publish_files(part["files"], snakemake.output[0], part["fingerprint"],
                          part["configfiles"], part["folders"],
                          snakemake.params.get("patterns"))
