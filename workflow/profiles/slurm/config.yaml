# Run the study on a SLURM cluster (needs snakemake-executor-plugin-slurm):
#   snakemake --workflow-profile workflow/profiles/slurm
# Set your account and partition below (or with --default-resources on the command line).
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
# as the default profile: an interrupted run resumes with the same command
rerun-incomplete: true
default-resources:
  slurm_account: "your-account"
  slurm_partition: "your-partition"
  runtime: 15
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  optimise_weights:
    runtime: 30
    mem_mb: 3000
  reference:
    runtime: 15
    mem_mb: 2000
