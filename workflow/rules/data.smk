rule dataset:
    output:
        dataset=directory("results/{action}/dataset"),
    log:
        "logs/dataset/{action}.log",
    wildcard_constraints:
        action="|".join(OTHER_ACTIONS) or "(?!)",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        source=source_of,
    script:
        "../scripts/dataset.py"


rule incorrect_dataset:
    output:
        dataset=directory("results/{action}/incorrect"),
    log:
        "logs/dataset/{action}-incorrect.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        source=incorrect_source,
    script:
        "../scripts/dataset.py"


rule folds:
    input:
        dataset="results/{action}/dataset",
    output:
        folds="results/{action}/folds.csv",
    log:
        "logs/folds/{action}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    params:
        n=config["folds"]["n"],
        seed=config["folds"]["seed"],
    script:
        "../scripts/folds.py"


rule physio_dataset:
    output:
        dataset=directory("results/{action}/dataset"),
        templates=directory("results/{action}/templates"),
        sessions=directory("results/{action}/sessions"),
    log:
        "logs/dataset/{action}.log",
    wildcard_constraints:
        action="|".join(PHYSIO_ACTIONS) or "(?!)",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=3000,
    params:
        source=source_of,
    script:
        "../scripts/physio_dataset.py"
