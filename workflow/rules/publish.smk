# `snakemake --cores 1 publish`: copy the tables and figures that the README shows into
# reports/<action>/ (committed), after a run.


rule publish_action:
    input:
        summary="results/{action}/summary.csv",
        latency="results/{action}/latency.csv",
        figures=expand("results/{{action}}/figures/{figure}.png", figure=FIGURES),
    output:
        summary="reports/{action}/summary.csv",
        latency="reports/{action}/latency.csv",
        figures=directory("reports/{action}/figures"),
    log:
        "logs/publish/{action}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        src=lambda wildcards: f"results/{wildcards.action}/figures",
    shell:
        "(cp {input.summary} {output.summary} && cp {input.latency} {output.latency}"
        " && mkdir -p {output.figures} && cp {params.src}/*.png {params.src}/*.csv"
        " {output.figures}/) 2> {log}"


rule publish:
    input:
        expand("reports/{action}/summary.csv", action=ACTIONS),
