rule figures:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        scores=f"{TABLES}/scores.csv",
        cma=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma.json"),
        variance=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/weights-variance.json"),
        histories=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/cma-history.csv"),
        latency=f"{RESULTS}/{{action}}/latency.csv",
        reference=f"{RESULTS}/{{action}}/fold-0/reference.json",
    output:
        [
            report(
                f"{RESULTS}/{{action}}/figures/{name}.png",
                caption=f"../report/{name}.rst",
                category="{action}",
                labels={"figure": FIGURE_TITLES[name]},
            )
            for name in FIGURES
        ],
    log:
        f"{LOGS}/figures/{{action}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        example_fraction=config["figures"]["example_fraction"],
        outdir=lambda wildcards: f"{RESULTS}/{wildcards.action}/figures",
    script:
        "../scripts/figures.py"


rule segment_figure:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
    output:
        png=report(
            f"{RESULTS}/{{action}}/figures/segments.png",
            caption="../report/segments.rst",
            category="{action}",
            labels={"figure": "segments cut from the signal, a sample of recordings"},
        ),
        csv=f"{RESULTS}/{{action}}/figures/segments.csv",
    log:
        f"{LOGS}/segment_figure/{{action}}.log",
    wildcard_constraints:
        action="|".join(SIGNAL_ACTIONS) or "(?!)",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    params:
        sample=config["figures"]["segment_sample"],
    script:
        "../scripts/segment_figure.py"
