# The paper's future work as rows of the ablation grid (issue 14): derivative features
# (each joint's turning), the online band, several references (k-medoids, k = 3, 5) and a
# PCA pose, each on oe-cma (the best method so far) and on wooe, paired against both.
# Run with a data set's config, e.g.
#   snakemake --cores 2 --configfile config/extensions.yaml
#   snakemake --cores 2 --configfile config/ui-prmd.yaml config/extensions.yaml
ablation: true
extensions:
  enabled: true
  turning: {lag_s: 0.1, gain: 4.0}
  pca: {components: 8}
  band: {speed: 1.5, width: 0.05}
publish_dir: reports/ablation
