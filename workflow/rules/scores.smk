rule score:
    input:
        unpack(grid_weights),
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        reference=f"{RESULTS}/{{action}}/fold-{{fold}}/reference.json",
        variance=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-variance.json",
        cma=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma.json",
    output:
        scores=f"{RESULTS}/{{action}}/fold-{{fold}}/scores.csv",
        # the grid's own table (every method), beside the protocol's six
        grid=[f"{RESULTS}/{{action}}/grid/fold-{{fold}}/scores.csv"] if ABLATION else [],
    log:
        f"{LOGS}/score/{{action}}/fold-{{fold}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=2000,
    params:
        fractions=config["scoring"]["fractions"],
        diagonal_weight=config["scoring"]["diagonal_weight"],
        methods=methods(),
        grid_cma=GRID_CMA + FEATURE_CMA,
        extensions=config["extensions"] if EXTENDED else {},
    script:
        "../scripts/score.py"


# the methods a further CMA-ES seed moves, scored with that seed's weights
use rule score as score_seed with:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        reference=f"{RESULTS}/{{action}}/fold-{{fold}}/reference.json",
        variance=f"{RESULTS}/{{action}}/fold-{{fold}}/weights-variance.json",
        cma=f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/weights-cma.json",
    output:
        scores=f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/scores.csv",
        grid=[],
    log:
        f"{LOGS}/score/{{action}}/fold-{{fold}}-seed-{{seed}}.log",
    params:
        fractions=config["scoring"]["fractions"],
        diagonal_weight=config["scoring"]["diagonal_weight"],
        methods=SEEDED,
        grid_cma=[],
        extensions={},


rule aggregate:
    input:
        unpack(per_seed(f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/scores.csv")),
        scores=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/scores.csv"),
    output:
        summary=report(
            f"{RESULTS}/{{action}}/summary.csv",
            caption="../report/summary.rst",
            category="{action}",
            labels={"table": "quality per method and fraction"},
        ),
        scores=f"{RESULTS}/{{action}}/scores.csv",
        paired=report(
            f"{RESULTS}/{{action}}/paired_tests.csv",
            caption="../report/paired_tests.rst",
            category="{action}",
            labels={"table": "paired tests per recording"},
        ),
        headline=report(
            f"{RESULTS}/{{action}}/headline.csv",
            caption="../report/headline.rst",
            category="{action}",
            labels={"table": "methods ranked (headline)"},
        ),
        seeds=f"{RESULTS}/{{action}}/seeds.csv",
    log:
        f"{LOGS}/aggregate/{{action}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    params:
        first_seed=config["cma"]["seed"],
    script:
        "../scripts/aggregate.py"


use rule aggregate as aggregate_grid with:
    input:
        unpack(per_seed(f"{RESULTS}/{{action}}/fold-{{fold}}/seed-{{seed}}/scores.csv")),
        scores=per_fold(f"{RESULTS}/{{action}}/grid/fold-{{fold}}/scores.csv"),
    output:
        summary=report(
            f"{RESULTS}/{{action}}/grid/summary.csv",
            caption="../report/summary.rst",
            category="{action}",
            labels={"table": "quality per method and fraction (the grid)"},
        ),
        scores=f"{RESULTS}/{{action}}/grid/scores.csv",
        paired=report(
            f"{RESULTS}/{{action}}/grid/paired_tests.csv",
            caption="../report/paired_tests.rst",
            category="{action}",
            labels={"table": "paired tests per recording (the grid)"},
        ),
        headline=report(
            f"{RESULTS}/{{action}}/grid/headline.csv",
            caption="../report/headline.rst",
            category="{action}",
            labels={"table": "methods ranked (the grid)"},
        ),
    log:
        f"{LOGS}/aggregate_grid/{{action}}.log",


rule latency:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        reference=f"{RESULTS}/{{action}}/fold-{config['latency']['fold']}/reference.json",
        weights=f"{RESULTS}/{{action}}/fold-{config['latency']['fold']}/weights-cma.json",
    output:
        latency=f"{RESULTS}/{{action}}/latency.csv",
    log:
        f"{LOGS}/latency/{{action}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=10,
        mem_mb=1000,
    params:
        fold=config["latency"]["fold"],
        repeats=config["latency"]["repeats"],
        reference_lengths=config["latency"]["reference_lengths"],
    script:
        "../scripts/latency.py"


rule band_tempo:
    input:
        dataset=f"{RESULTS}/{{action}}/dataset",
        folds=f"{RESULTS}/{{action}}/folds.csv",
        references=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/reference.json"),
        cma=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma.json"),
        cma_plain=per_fold(f"{RESULTS}/{{action}}/fold-{{fold}}/weights-cma-plain.json"),
    output:
        scores=f"{RESULTS}/{{action}}/band_tempo.csv",
        png=report(
            f"{RESULTS}/{{action}}/figures/band_tempo.png",
            caption="../report/band_tempo.rst",
            category="{action}",
            labels={"figure": "the online band on faster and slower inputs"},
        ),
        csv=f"{RESULTS}/{{action}}/figures/band_tempo.csv",
    log:
        f"{LOGS}/band_tempo/{{action}}.log",
    conda:
        "../envs/wooedtw.yaml"
    resources:
        runtime=20,
        mem_mb=2000,
    params:
        band=config["extensions"]["band"],
        fractions=config["scoring"]["fractions"],
    script:
        "../scripts/band_tempo.py"
