# wooedtw benchmark workflow: table of contents.
# Until the full study lands (data -> folds -> weights -> scores -> figures -> report),
# the main job is the speed benchmark of the alignment core.
import sys


configfile: "config/config.yaml"


rule all:
    input:
        "results/bench.txt",


rule bench:
    output:
        "results/bench.txt",
    log:
        "logs/bench.log",
    params:
        python=sys.executable,
        quick="--quick" if config.get("bench", {}).get("quick", False) else "",
    shell:
        "{params.python} -m wooedtw bench {params.quick} > {output}.tmp 2> {log}"
        " && mv {output}.tmp {output}"
