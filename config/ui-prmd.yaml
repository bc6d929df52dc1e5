# The study on the real UI-PRMD recordings (Vicon): deep squat, inline lunge, sit to stand
# (segments from the pelvis height), standing straight leg raise (the raised leg's ankle
# height) and standing shoulder abduction (the raised arm's shoulder abduction angle).
# Set the data folder on the command line if it is elsewhere:
#   snakemake --cores 2 --configfile config/ui-prmd.yaml \
#     --config uiprmd_path=/path/to/ui-prmd
uiprmd_path: ../shared/data/ui-prmd
publish_dir: reports/ui-prmd
actions:
  - name: m01
    source: ui-prmd
    movement: m01
  - name: m03
    source: ui-prmd
    movement: m03
    segments: [preparation, stepping down, lunge hold, rising, wrap-up]
  - name: m05
    source: ui-prmd
    movement: m05
    segments: [standing, sitting down, seated, standing up, standing again]
  - name: m06
    source: ui-prmd
    movement: m06
    segments: [standing, raising, raised, lowering, standing again]
    signal: {markers: [RANK], axis: z, direction: rise, side: either}
  - name: m07
    source: ui-prmd
    movement: m07
    segments: [arm down, raising, arm up, lowering, arm down again]
    signal: {angle: Right shoulder, component: X, direction: rise, side: either}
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
