# `snakemake --cores 1 publish`: copy the tables and figures that the README shows into
# <publish_dir>/<part>/ (committed), after a run. Each part is stamped with the
# fingerprint of the configuration that made it (wooedtw.study.publish); the guard
# refuses to replace a part another configuration made, unless publish_overwrite is set.
rule publish_guard:
    input:
        records=expand(f"{RESULTS}/{{part}}/{RECORD}", part=PARTS),
    output:
        temp(f"{RESULTS}/.publish-guard"),
    log:
        f"{LOGS}/publish/guard.log",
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
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{TABLES}/summary.csv",
        latency=f"{RESULTS}/{{action}}/latency.csv",
        paired=f"{TABLES}/paired_tests.csv",
        seeds=f"{RESULTS}/{{action}}/seeds.csv",
        figures=expand(f"{RESULTS}/{{{{action}}}}/figures/{{figure}}.png", figure=FIGURES),
        segments=segment_figure,
        band_tempo=band_tempo_figure,
    output:
        directory(f"{PUBLISH}/{{action}}"),
    log:
        f"{LOGS}/publish/{{action}}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=lambda wildcards, input: published(
            wildcards.action,
            {
                "summary.csv": input.summary,
                "latency.csv": input.latency,
                "paired_tests.csv": input.paired,
                "seeds.csv": input.seeds,
            },
            {"figures": f"{RESULTS}/{wildcards.action}/figures"},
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
