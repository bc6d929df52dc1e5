# The counting study (config counting.enabled): repetitions counted back to back in
# camera-pose videos (landmarks + a table of every repetition), by templates from the
# other fold's videos and by each video's own first repetition; docs/camera-pose.md.


rule counting_study:
    output:
        summary=f"results/{COUNTING_NAME}/summary.csv",
        counts=f"results/{COUNTING_NAME}/counts.csv",
        headline=report(
            f"results/{COUNTING_NAME}/headline.csv",
            caption="../report/headline_counting.rst",
            category="counting",
            labels={"table": "repetition counts (headline)"},
        ),
        figure=report(
            f"results/{COUNTING_NAME}/figures/counting.png",
            caption="../report/counting.rst",
            category="counting",
            labels={"figure": "counting error per action"},
        ),
    log:
        f"logs/{COUNTING_NAME}/study.log",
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
        guard="results/.publish-guard",
        summary=f"results/{COUNTING_NAME}/summary.csv",
    output:
        directory(f"{PUBLISH}/{COUNTING_NAME}"),
    log:
        f"logs/publish/{COUNTING_NAME}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=published(
            COUNTING_NAME,
            folders={"figures": f"results/{COUNTING_NAME}/figures"},
        ),
        patterns={"*.csv": f"results/{COUNTING_NAME}"},
    script:
        "../scripts/publish.py"
