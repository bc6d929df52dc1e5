rule reference:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
    output:
        reference=f"{RESULTS}/{{action}}/fold-{{fold}}/reference.json",
    log:
        f"{LOGS}/reference/{{action}}/fold-{{fold}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        choice=config["reference"],
    script:
        "../scripts/reference.py"


rule variance_weights:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
    output:
        weights=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-variance.json",
    log:
        f"{LOGS}/variance_weights/{{action}}/fold-{{fold}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/variance_weights.py"


rule optimise_weights:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        reference=f"{RESULTS}/{{action}}/fold-{{fold}}/reference.json",
    output:
        weights=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma.json",
        history=f"{RESULTS}/{{action}}/fold-{{fold}}/cma-history.csv",
    log:
        f"{LOGS}/optimise_weights/{{action}}/fold-{{fold}}.log",
    conda:
        "../envs/wooedtw.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=3000,
    params:
        cma=cma_settings,
        recursion="plw",
        diagonal_weight=config["scoring"]["diagonal_weight"],
    script:
        "../scripts/optimise_weights.py"


use rule optimise_weights as optimise_weights_grid with:
    output:
        weights=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma-{{recursion}}.json",
        history=f"{RESULTS}/{{action}}/fold-{{fold}}/cma-{{recursion}}-history.csv",
    log:
        f"{LOGS}/optimise_weights/{{action}}/fold-{{fold}}-{{recursion}}.log",
    params:
        cma=cma_settings,
        recursion=lambda wildcards: wildcards.recursion,
        diagonal_weight=config["scoring"]["diagonal_weight"],


use rule optimise_weights as optimise_weights_features with:
    output:
        weights=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma-{{features}}-{{frecursion}}.json",
        history=f"{RESULTS}/{{action}}/fold-{{fold}}/cma-{{features}}-{{frecursion}}-history.csv",
    log:
        f"{LOGS}/optimise_weights/{{action}}/fold-{{fold}}-{{features}}-{{frecursion}}.log",
    params:
        cma=cma_settings,
        recursion=lambda wildcards: wildcards.frecursion,
        diagonal_weight=config["scoring"]["diagonal_weight"],
        features=lambda wildcards: wildcards.features,
        feature_settings=lambda wildcards: config["extensions"][wildcards.features],


use rule optimise_weights as optimise_weights_seed with:
    output:
        weights=f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/weights-cma.json",
        history=f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/cma-history.csv",
    log:
        f"{LOGS}/optimise_weights/{{action}}/fold-{{fold}}-seed-{{seed}}.log",
    params:
        cma=lambda wildcards: {**cma_settings(wildcards), "seed": int(wildcards.seed)},
        recursion="plw",
        diagonal_weight=config["scoring"]["diagonal_weight"],
