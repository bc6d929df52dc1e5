# `snakemake --cores 1 publish`: copy the tables and figures that the README shows into
# <publish_dir>/<part>/ (committed), after a run. Each part is stamped with the
# fingerprint of the configuration that made it (wooedtw.study.publish); the guard
# refuses to replace a part another configuration made, unless publish_overwrite is set.
rule publish_guard:
    input:
        records=expand(f"results/{{part}}/{RECORD}", part=PARTS),
    output:
        temp("results/.publish-guard"),
    log:
        "logs/publish/guard.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        publish_dir=PUBLISH,
        parts=PUBLISHED,
        overwrite=config["publish_overwrite"],
        configfiles=CONFIGFILES,
    script:
        "../scripts/publish_guard.py"


rule publish_action:
    input:
        guard="results/.publish-guard",
        summary=f"{TABLES}/summary.csv",
        latency="results/{action}/latency.csv",
        paired=f"{TABLES}/paired_tests.csv",
        figures=expand("results/{{action}}/figures/{figure}.png", figure=FIGURES),
        segments=segment_figure,
        band_tempo=band_tempo_figure,
    output:
        directory(f"{PUBLISH}/{{action}}"),
    log:
        "logs/publish/{action}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=lambda wildcards, input: published(
            wildcards.action,
            {
                "summary.csv": input.summary,
                "latency.csv": input.latency,
                "paired_tests.csv": input.paired,
            },
            {"figures": f"results/{wildcards.action}/figures"},
        ),
    script:
        "../scripts/publish.py"


rule publish:
    input:
        expand(f"{PUBLISH}/{{action}}", action=ACTIONS),
        [f"{PUBLISH}/{LIVE}"] if SESSIONS else [],
        [f"{PUBLISH}/{ASSESSED}"] if ASSESS else [],
        [f"{PUBLISH}/{CONTINUOUS_NAME}"] if CONTINUOUS else [],
        [f"{PUBLISH}/{RECORDINGS_NAME}"] if RECORDINGS else [],
        [f"{PUBLISH}/{COUNTING_NAME}"] if COUNTING else [],
