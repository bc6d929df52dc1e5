# Snakemake's default workflow profile (found beside the Snakefile, used by every run
# unless --workflow-profile says otherwise). An interrupted run (Ctrl-C, a lost session)
# leaves files Snakemake marks incomplete; every output here is written atomically, so
# the same command simply makes them again instead of stopping with
# IncompleteFilesException. After a hard kill (SIGKILL, a power cut) run
# `snakemake --unlock` once first.
rerun-incomplete: true
