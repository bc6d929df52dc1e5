# The real continuous sessions study (config continuous.enabled): the monitor on the
# physiotherapy data set's test sessions under MTMM-DTW's protocols; docs/continuous.md.
# Its parts (own templates at both operating points with leave one exercise out, the
# same with the whole template sessions where the actions find more templates in them,
# the population protocol, SPRING) are jobs that run side by side; `continuous` combines them
# into the tables one job would write; `continuous_levers` measures each lever against
# movement no template is of on the own part's events (docs/open-set.md).


rule continuous_part:
    input:
        unpack(continuous_inputs),
    output:
        part=directory(f"{RESULTS}/{CONTINUOUS_NAME}/parts/{{part}}"),
    log:
        f"{LOGS}/{CONTINUOUS_NAME}/{{part}}.log",
    wildcard_constraints:
        part="own|session|population|spring",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=45,
        mem_mb=4000,
    params:
        actions=CONTINUOUS_ACTIONS,
        monitor=config["continuous"]["monitor"],
        onset_grid=config["continuous"]["onset_grid"],
        spring_grid=config["continuous"]["spring_grid"],
        recursion=config["continuous"]["recursion"],
        unknown_alarm_weight=config["continuous"]["unknown_alarm_weight"],
        spread_exponents=config["continuous"]["spread_exponents"],
    script:
        "../scripts/continuous_part.py"


rule continuous_levers:
    input:
        unpack(lambda wildcards: continuous_files("own")),
        own=f"{RESULTS}/{CONTINUOUS_NAME}/parts/own",
    output:
        levers=f"{RESULTS}/{CONTINUOUS_NAME}/levers.csv",
    log:
        f"{LOGS}/{CONTINUOUS_NAME}/levers.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=20,
        mem_mb=3000,
    params:
        actions=CONTINUOUS_ACTIONS,
        monitor=config["continuous"]["monitor"],
    script:
        "../scripts/continuous_levers.py"


rule continuous:
    input:
        parts=expand(f"{RESULTS}/{CONTINUOUS_NAME}/parts/{{part}}", part=CONTINUOUS_PARTS),
        levers=f"{RESULTS}/{CONTINUOUS_NAME}/levers.csv",
    output:
        summary=f"{RESULTS}/{CONTINUOUS_NAME}/summary.csv",
        headline=report(
            f"{RESULTS}/{CONTINUOUS_NAME}/headline.csv",
            caption="../report/headline_continuous.rst",
            category="continuous sessions",
            labels={"table": "MTMM-DTW's figures and ours (headline)"},
        ),
        sessions=f"{RESULTS}/{CONTINUOUS_NAME}/sessions.csv",
        matches=f"{RESULTS}/{CONTINUOUS_NAME}/matches.csv",
        factors=f"{RESULTS}/{CONTINUOUS_NAME}/factors.csv",
        timeline=report(
            f"{RESULTS}/{CONTINUOUS_NAME}/figures/timeline.png",
            caption="../report/continuous_timeline.rst",
            category="continuous sessions",
            labels={"figure": "one subject's sessions: truth and detections"},
        ),
    log:
        f"{LOGS}/{CONTINUOUS_NAME}.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    params:
        out=lambda wildcards, output: str(Path(output.summary).parent),
    script:
        "../scripts/continuous.py"


rule publish_continuous:
    input:
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{RESULTS}/{CONTINUOUS_NAME}/summary.csv",
    output:
        directory(f"{PUBLISH}/{CONTINUOUS_NAME}"),
    log:
        f"{LOGS}/publish/{CONTINUOUS_NAME}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=published(
            CONTINUOUS_NAME,
            folders={"figures": f"{RESULTS}/{CONTINUOUS_NAME}/figures"},
        ),
        patterns={"*.csv": f"{RESULTS}/{CONTINUOUS_NAME}"},
    script:
        "../scripts/publish.py"
