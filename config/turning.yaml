# Derivative features (the paper's future work: derivative DTW): the synthetic squats and
# UI-PRMD m01, m03 and m05 with a turning pseudo-joint per joint (its rotation over the
# last 0.1 s, angle x 4, causal; wooedtw.data.features), CMA-ES weighing pose and turning per
# joint. Run it in its own folder and compare with the plain run (docs/ablation.md "Derivative
# features"):
#   snakemake --cores 2 --directory /tmp/turning --configfile config/turning.yaml \
#     --config uiprmd_path=$PWD/../shared/data/ui-prmd
#   wooedtw compare results /tmp/turning/results squat m01 m03 m05 --labels pose turning
uiprmd_path: ../shared/data/ui-prmd
publish_dir: reports/turning
actions:
  - name: squat
    source: synthetic
    features: {turning: {lag_s: 0.1, gain: 4.0}}
  - name: m01
    source: ui-prmd
    movement: m01
    features: {turning: {lag_s: 0.1, gain: 4.0}}
  - name: m03
    source: ui-prmd
    movement: m03
    segments: [preparation, stepping down, lunge hold, rising, wrap-up]
    features: {turning: {lag_s: 0.1, gain: 4.0}}
  - name: m05
    source: ui-prmd
    movement: m05
    segments: [standing, sitting down, seated, standing up, standing again]
    features: {turning: {lag_s: 0.1, gain: 4.0}}
folds:
  n: 5
  seed: 1
reference: medoid
cma:
  iterations: 300
  seed: 1
  seeds: 1  # one search per fold (the default study measures the spread over seeds)
scoring:
  fractions: [0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  diagonal_weight: 2.0
latency:
  fold: 0
  repeats: 3
  reference_lengths: [100, 200, 400, 600]
figures:
  example_fraction: 1.0
