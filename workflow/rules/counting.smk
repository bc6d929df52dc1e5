# The counting study (config counting.enabled): repetitions counted back to back in
# camera-pose videos (landmarks + a table of every repetition), by templates from the
# other fold's videos and by each video's own first repetition; docs/camera-pose.md.


rule counting_study:
    output:
        summary=f"{RESULTS}/{COUNTING_NAME}/summary.csv",
        counts=f"{RESULTS}/{COUNTING_NAME}/counts.csv",
        headline=report(
            f"{RESULTS}/{COUNTING_NAME}/headline.csv",
            caption="../report/headline_counting.rst",
            category="counting",
            labels={"table": "repetition counts (headline)"},
        ),
        figure=report(
            f"{RESULTS}/{COUNTING_NAME}/figures/counting.png",
            caption="../report/counting.rst",
            category="counting",
            labels={"figure": "counting error per action"},
        ),
    log:
        f"{LOGS}/{COUNTING_NAME}/study.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=20,
        mem_mb=4000,
    params:
        counting=config["counting"],
        out=lambda wildcards, output: str(Path(output.summary).parent),
    script:
        "../scripts/counting_study.py"


rule publish_counting:
    input:
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{RESULTS}/{COUNTING_NAME}/summary.csv",
    output:
        directory(f"{PUBLISH}/{COUNTING_NAME}"),
    log:
        f"{LOGS}/publish/{COUNTING_NAME}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=published(
            COUNTING_NAME,
            folders={"figures": f"{RESULTS}/{COUNTING_NAME}/figures"},
        ),
        patterns={"*.csv": f"{RESULTS}/{COUNTING_NAME}"},
    script:
        "../scripts/publish.py"
