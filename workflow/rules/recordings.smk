# The continuous study on anyone's own recordings (config recordings.enabled): whole
# recordings of any format and an annotation table (or labelled segments, split into
# repetitions) -> executions and sessions -> templates from named recordings, followed on
# the other sessions; docs/own-recordings.md.


rule recordings_repetitions:
    output:
        annotations=f"{RESULTS}/{RECORDINGS_NAME}/repetitions.csv",
        segments=f"{RESULTS}/{RECORDINGS_NAME}/segments.csv",
    log:
        f"{LOGS}/{RECORDINGS_NAME}/repetitions.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=3000,
    params:
        recordings=config["recordings"],
    script:
        "../scripts/recordings_repetitions.py"


rule recordings_ingest:
    input:
        annotations=recordings_annotations,
    output:
        recordings=directory(f"{RESULTS}/{RECORDINGS_NAME}/recordings"),
    log:
        f"{LOGS}/{RECORDINGS_NAME}/ingest.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=20,
        mem_mb=4000,
    params:
        recordings=config["recordings"],
    script:
        "../scripts/recordings_ingest.py"


rule recordings_study:
    input:
        recordings=f"{RESULTS}/{RECORDINGS_NAME}/recordings",
        # the labelled segments, where the config gives them: movements without templates
        segments=(
            [f"{RESULTS}/{RECORDINGS_NAME}/segments.csv"]
            if config["recordings"]["segments"]
            else []
        ),
    output:
        summary=f"{RESULTS}/{RECORDINGS_NAME}/summary.csv",
        headline=report(
            f"{RESULTS}/{RECORDINGS_NAME}/headline.csv",
            caption="../report/headline_recordings.rst",
            category="own recordings",
            labels={"table": "repetitions found and false alarms (headline)"},
        ),
        actions=f"{RESULTS}/{RECORDINGS_NAME}/actions.csv",
        sessions=f"{RESULTS}/{RECORDINGS_NAME}/sessions.csv",
        events=f"{RESULTS}/{RECORDINGS_NAME}/events.csv",
        unknown=f"{RESULTS}/{RECORDINGS_NAME}/unknown.csv",
        unknown_movements=f"{RESULTS}/{RECORDINGS_NAME}/unknown_movements.csv",
        timeline=report(
            f"{RESULTS}/{RECORDINGS_NAME}/figures/timeline.png",
            caption="../report/recordings_timeline.rst",
            category="own recordings",
            labels={"figure": "the first run's sessions: truth and detections"},
        ),
    log:
        f"{LOGS}/{RECORDINGS_NAME}/study.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        recordings=config["recordings"],
        out=lambda wildcards, output: str(Path(output.summary).parent),
    script:
        "../scripts/recordings_study.py"


rule publish_recordings:
    input:
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{RESULTS}/{RECORDINGS_NAME}/summary.csv",
    output:
        directory(f"{PUBLISH}/{RECORDINGS_NAME}"),
    log:
        f"{LOGS}/publish/{RECORDINGS_NAME}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=published(
            RECORDINGS_NAME,
            folders={"figures": f"{RESULTS}/{RECORDINGS_NAME}/figures"},
        ),
        patterns={"*.csv": f"{RESULTS}/{RECORDINGS_NAME}"},
    script:
        "../scripts/publish.py"
