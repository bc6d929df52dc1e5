# The assessment study (config assessment.enabled): correct vs incorrect repetitions of
# every test subject, assessors from training subjects only; see docs/assessment.md.


rule assessment:
    input:
        unpack(assessment_inputs),
    output:
        summary=f"results/{ASSESSED}/summary.csv",
        headline=report(
            f"results/{ASSESSED}/headline.csv",
            caption="../report/headline_assessment.rst",
            category="assessment",
            labels={"table": "balanced accuracy and ROC AUC (headline)"},
        ),
        folds=f"results/{ASSESSED}/folds.csv",
        paired=f"results/{ASSESSED}/paired_tests.csv",
        predictions=f"results/{ASSESSED}/predictions.csv",
        feedback=f"results/{ASSESSED}/feedback.csv",
        sample=f"results/{ASSESSED}/figures/feedback.csv",
        roc=report(
            f"results/{ASSESSED}/figures/roc.png",
            caption="../report/assess_roc.rst",
            category="assessment",
            labels={"figure": "ROC curves per action"},
        ),
        deviation=report(
            f"results/{ASSESSED}/figures/deviation.png",
            caption="../report/assess_deviation.rst",
            category="assessment",
            labels={"figure": "deviation profiles, correct vs incorrect"},
        ),
        check=report(
            f"results/{ASSESSED}/figures/feedback.png",
            caption="../report/assess_feedback.rst",
            category="assessment",
            labels={"figure": "feedback check on a sample"},
        ),
    log:
        f"logs/{ASSESSED}.log",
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
        sample=f"results/{ASSESSED}/figures/feedback.csv",
        predictions=f"results/{ASSESSED}/predictions.csv",
        feedback=f"results/{ASSESSED}/feedback.csv",
    output:
        directory(f"results/{ASSESSED}/animations"),
    log:
        f"logs/{ASSESSED}-animations.log",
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
        guard="results/.publish-guard",
        summary=f"results/{ASSESSED}/summary.csv",
        animations=([f"results/{ASSESSED}/animations"] if config["assessment"]["animate"] else []),
    output:
        directory(f"{PUBLISH}/{ASSESSED}"),
    log:
        f"logs/publish/{ASSESSED}.log",
    conda:
        "../envs/wooedtw.yaml"
    params:
        part=lambda wildcards, input: published(
            ASSESSED,
            {
                f"{t}.csv": f"results/{ASSESSED}/{t}.csv"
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
                "figures": f"results/{ASSESSED}/figures",
                **({"animations": input.animations[0]} if input.animations else {}),
            },
        ),
    script:
        "../scripts/publish.py"
