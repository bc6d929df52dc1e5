# The same study on UI-PRMD's Kinect recordings of the same repetitions (30 Hz, 22 joints,
# a consumer sensor): the paper's six methods per movement, then the assessment, so a
# reader sees what a home setup costs against the optical system (config/assessment.yaml).
# Segments come from the Kinect's own spine-base height (its joint 0), the Vicon rule on
# the Kinect's pelvis.
#   snakemake --cores 2 --configfile config/kinect.yaml
uiprmd_path: ../shared/data/ui-prmd
publish_dir: reports/ui-prmd-kinect
actions:
  - name: m01k
    source: ui-prmd
    sensor: kinect
    movement: m01
  - name: m03k
    source: ui-prmd
    sensor: kinect
    movement: m03
    segments: [preparation, stepping down, lunge hold, rising, wrap-up]
  - name: m05k
    source: ui-prmd
    sensor: kinect
    movement: m05
    segments: [standing, sitting down, seated, standing up, standing again]
assessment:
  enabled: true
  name: assessment-kinect
  mirror: [m03k]
  animate: 0  # the Kinect files hold joint offsets from unnamed parents: no stick figure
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
