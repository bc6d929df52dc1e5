# The assessment study (config assessment.enabled): correct vs incorrect repetitions of
# every test subject, assessors from training subjects only; see docs/assessment.md.


rule assessment:
    input:
        unpack(assessment_inputs),
    output:
        summary=f"{RESULTS}/{ASSESSED}/summary.csv",
        headline=report(
            f"{RESULTS}/{ASSESSED}/headline.csv",
            caption="../report/headline_assessment.rst",
            category="assessment",
            labels={"table": "balanced accuracy and ROC AUC (headline)"},
        ),
        folds=f"{RESULTS}/{ASSESSED}/folds.csv",
        paired=f"{RESULTS}/{ASSESSED}/paired_tests.csv",
        predictions=f"{RESULTS}/{ASSESSED}/predictions.csv",
        feedback=f"{RESULTS}/{ASSESSED}/feedback.csv",
        sample=f"{RESULTS}/{ASSESSED}/figures/feedback.csv",
        roc=report(
            f"{RESULTS}/{ASSESSED}/figures/roc.png",
            caption="../report/assess_roc.rst",
            category="assessment",
            labels={"figure": "ROC curves per action"},
        ),
        deviation=report(
            f"{RESULTS}/{ASSESSED}/figures/deviation.png",
            caption="../report/assess_deviation.rst",
            category="assessment",
            labels={"figure": "deviation profiles, correct vs incorrect"},
        ),
        check=report(
            f"{RESULTS}/{ASSESSED}/figures/feedback.png",
            caption="../report/assess_feedback.rst",
            category="assessment",
            labels={"figure": "feedback check on a sample"},
        ),
    log:
        f"{LOGS}/{ASSESSED}.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        actions=ASSESS_ACTIONS,
        mirror=config["assessment"]["mirror"],
        settings=config["assessment"]["settings"],
        axes=config["assessment"]["axes"],
        out=lambda wildcards, output: str(Path(output.summary).parent),
    script:
        "../scripts/assess.py"


rule animations:
    input:
        sample=f"{RESULTS}/{ASSESSED}/figures/feedback.csv",
        predictions=f"{RESULTS}/{ASSESSED}/predictions.csv",
        feedback=f"{RESULTS}/{ASSESSED}/feedback.csv",
    output:
        directory(f"{RESULTS}/{ASSESSED}/animations"),
    log:
        f"{LOGS}/{ASSESSED}-animations.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        results=lambda wildcards, input: str(Path(input.sample).parents[2]),
        assessed=ASSESSED,
        per_action=config["assessment"]["animate"],
        uiprmd=config["uiprmd_path"],
    script:
        "../scripts/animations.py"


rule publish_assessment:
    input:
        guard=f"{RESULTS}/.publish-guard",
        summary=f"{RESULTS}/{ASSESSED}/summary.csv",
        animations=([f"{RESULTS}/{ASSESSED}/animations"] if config["assessment"]["animate"] else []),
    output:
        directory(f"{PUBLISH}/{ASSESSED}"),
    log:
        f"{LOGS}/publish/{ASSESSED}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=lambda wildcards, input: published(
            ASSESSED,
            {
                f"{t}.csv": f"{RESULTS}/{ASSESSED}/{t}.csv"
                for t in (
                    "summary",
                    "headline",
                    "folds",
                    "paired_tests",
                    "within_subject",
                    "feedback",
                    "feedback_hits",
                )
            },
            {
                "figures": f"{RESULTS}/{ASSESSED}/figures",
                **({"animations": input.animations[0]} if input.animations else {}),
            },
        ),
    script:
        "../scripts/publish.py"
