rule dataset:
    output:
        dataset=directory(f"{RESULTS}/{{action}}/dataset"),
    log:
        f"{LOGS}/dataset/{{action}}.log",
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
        dataset=directory(f"{RESULTS}/{{action}}/incorrect"),
    log:
        f"{LOGS}/dataset/{{action}}-incorrect.log",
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
        dataset=f"{RESULTS}/{{action}}/dataset",
    output:
        folds=f"{RESULTS}/{{action}}/folds.csv",
    log:
        f"{LOGS}/folds/{{action}}.log",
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
        dataset=directory(f"{RESULTS}/{{action}}/dataset"),
        templates=directory(f"{RESULTS}/{{action}}/templates"),
        sessions=directory(f"{RESULTS}/{{action}}/sessions"),
    log:
        f"{LOGS}/dataset/{{action}}.log",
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
