# `snakemake --cores 1 publish`: copy the tables and figures that the README shows into
# <publish_dir>/<action>/ (committed), after a run.
PUBLISH = config["publish_dir"]


rule publish_action:
    input:
        summary="results/{action}/summary.csv",
        latency="results/{action}/latency.csv",
        paired="results/{action}/paired_tests.csv",
        figures=expand("results/{{action}}/figures/{figure}.png", figure=FIGURES),
        segments=segment_figure,
        band_tempo=band_tempo_figure,
    output:
        summary=f"{PUBLISH}/{{action}}/summary.csv",
        latency=f"{PUBLISH}/{{action}}/latency.csv",
        paired=f"{PUBLISH}/{{action}}/paired_tests.csv",
        figures=directory(f"{PUBLISH}/{{action}}/figures"),
    log:
        "logs/publish/{action}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        src=lambda wildcards: f"results/{wildcards.action}/figures",
    shell:
        "(cp {input.summary} {output.summary} && cp {input.latency} {output.latency}"
        " && cp {input.paired} {output.paired}"
        " && mkdir -p {output.figures} && cp {params.src}/*.png {params.src}/*.csv"
        " {output.figures}/) 2> {log}"


rule publish:
    input:
        expand(f"{PUBLISH}/{{action}}/summary.csv", action=ACTIONS),
        [f"{PUBLISH}/{LIVE}"] if SESSIONS else [],
        [f"{PUBLISH}/{ASSESSED}"] if ASSESS else [],
        [f"{PUBLISH}/{CONTINUOUS_NAME}"] if CONTINUOUS else [],
