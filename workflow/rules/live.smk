# The live-sessions study (config sessions.enabled): sessions of every test subject,
# monitors from training subjects only; see docs/live.md.


rule live:
    input:
        unpack(live_inputs),
    output:
        summary=f"{RESULTS}/{LIVE}/summary.csv",
        headline=report(
            f"{RESULTS}/{LIVE}/headline.csv",
            caption="../report/headline_live.rst",
            category="live sessions",
            labels={"table": "detection and labels (headline)"},
        ),
        subjects=f"{RESULTS}/{LIVE}/subjects.csv",
        matches=f"{RESULTS}/{LIVE}/matches.csv",
        folds=f"{RESULTS}/{LIVE}/folds.csv",
        timing=f"{RESULTS}/{LIVE}/timing.csv",
        protocols=f"{RESULTS}/{LIVE}/protocols.csv",
        timeline=report(
            f"{RESULTS}/{LIVE}/figures/timeline.png",
            caption="../report/live_timeline.rst",
            category="live sessions",
            labels={"figure": "one session: truth, ceiling, live and final labels"},
        ),
        delays=report(
            f"{RESULTS}/{LIVE}/figures/delays.png",
            caption="../report/live_delays.rst",
            category="live sessions",
            labels={"figure": "onset and end delays"},
        ),
    log:
        f"{LOGS}/{LIVE}.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        actions=LIVE_ACTIONS,
        mirror=config["sessions"]["mirror"],
        session=config["sessions"]["session"],
        out=lambda wildcards, output: str(Path(output.summary).parent),
        monitor=config["sessions"]["monitor"],
        onset_grid=config["sessions"]["onset_grid"],
        spring_grid=config["sessions"]["spring_grid"],
        recursion=config["sessions"]["recursion"],
        assess=config["sessions"]["assess"],
        leave_one_out=config["sessions"]["leave_one_out"],
        turning=(
            [config["extensions"]["turning"]["lag_s"], config["extensions"]["turning"]["gain"]]
            if config["sessions"]["turning"]
            else None
        ),
    script:
        "../scripts/live.py"


rule publish_live:
    input:
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{RESULTS}/{LIVE}/summary.csv",
    output:
        directory(f"{PUBLISH}/{LIVE}"),
    log:
        f"{LOGS}/publish/{LIVE}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=published(
            LIVE,
            folders={"figures": f"{RESULTS}/{LIVE}/figures"},
        ),
        patterns={"*.csv": f"{RESULTS}/{LIVE}"},
    script:
        "../scripts/publish.py"
