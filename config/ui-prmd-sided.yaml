# UI-PRMD's one-sided movements brought to one side (docs/mirroring.md): the inline lunge
# (s02, s07, s10 lead with the left leg), the standing straight leg raise and the standing
# shoulder abduction (s07, s10 use the left limb). Each recording's leading side is found
# from its joints (wooedtw.data.sides) and the less common side is mirrored by UI-PRMD's
# estimated reflection, so every recording meets a reference of its own side; the side
# of every recording is in results/<action>/dataset/manifest.csv and the log.
# config/ui-prmd.yaml runs the same movements as recorded (the "before").
uiprmd_path: ../shared/data/ui-prmd
publish_dir: reports/ui-prmd-sided
actions:
  - name: m03s
    source: ui-prmd
    movement: m03
    segments: [preparation, stepping down, lunge hold, rising, wrap-up]
    one_side: true
  - name: m06s
    source: ui-prmd
    movement: m06
    segments: [standing, raising, raised, lowering, standing again]
    signal: {markers: [RANK], axis: z, direction: rise, side: either}
    one_side: true
  - name: m07s
    source: ui-prmd
    movement: m07
    segments: [arm down, raising, arm up, lowering, arm down again]
    signal: {angle: Right shoulder, component: X, direction: rise, side: either}
    one_side: true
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
