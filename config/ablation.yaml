# The paper-scale synthetic squat study with the whole ablation grid (issue "which change
# matters?"): joint weights x recursion, symmetric2, and WOOE-DTW with the open end by
# D / (n + j). Run: snakemake --cores 2 --configfile config/ablation.yaml
ablation: true
publish_dir: reports/ablation
