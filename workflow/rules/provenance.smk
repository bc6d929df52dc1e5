# results/<part>/provenance.json: the commit, package versions, CPU and kernels that made
# the part's tables (wooedtw.study.provenance); a record, not a table (verify skips it).
rule provenance:
    output:
        record=f"{RESULTS}/{{part}}/{RECORD}",
    log:
        f"{LOGS}/provenance/{{part}}.log",
    wildcard_constraints:
        part="|".join(PARTS) or "(?!)",
    conda:
        "../envs/wooedtw.yaml"
    params:
        repo=workflow.basedir,
        lock=LOCK,
        configfiles=CONFIGFILES,
    script:
        "../scripts/provenance.py"
