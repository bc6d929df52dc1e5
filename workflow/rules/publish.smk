# `snakemake --cores 1 publish`: copy the tables and figures that the README shows into
# <publish_dir>/<part>/ (committed), after a run. Each part is stamped with the
# fingerprint of the configuration that made it (wooedtw.study.publish); the guard
# refuses to replace a part another configuration made, unless publish_overwrite is set.
from wooedtw.study import publish as _publish

PUBLISH = config["publish_dir"]
PUBLISHED = _publish.fingerprints(config)
# the files the user gave: the default config, read first, is the base of every run
CONFIGFILES = [
    Path(c).name
    for c in workflow.configfiles
    if Path(c).resolve() != Path(workflow.basedir, "config", "config.yaml").resolve()
]


def published(name, files=None, folders=None):
    """The params of a publish rule: what to copy into part `name`, and its stamp."""
    return {
        "files": files or {},
        "folders": folders or {},
        "fingerprint": PUBLISHED.get(name, ""),  # "" for a study this config does not run
        "configfiles": CONFIGFILES,
    }


rule publish_guard:
    output:
        temp("results/.publish-guard"),
    log:
        "logs/publish/guard.log",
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
        summary=TABLES + "/summary.csv",
        latency="results/{action}/latency.csv",
        paired=TABLES + "/paired_tests.csv",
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
