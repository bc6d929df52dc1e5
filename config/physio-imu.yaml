# Real continuous sessions from wearable sensors (docs/continuous.md): the Physical Therapy
# Exercises Dataset (5 subjects, 8 exercises, 5 Xsens units at 25 Hz, every execution
# annotated). The per-action study on each exercise's executions (5 subject-grouped folds:
# one subject each), then the continuous sessions study under MTMM-DTW's protocols.
#   snakemake --cores 2 --configfile config/physio-imu.yaml
physio_path: ../shared/data/physio-imu
publish_dir: reports/physio-imu
# found_templates: beside each template session's annotated execution per type, the other
# two it holds (found from that one), for the study's whole-template-session protocol
actions:
  - {name: e1, source: physio-imu, exercise: 1, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e2, source: physio-imu, exercise: 2, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e3, source: physio-imu, exercise: 3, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e4, source: physio-imu, exercise: 4, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e5, source: physio-imu, exercise: 5, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e6, source: physio-imu, exercise: 6, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e7, source: physio-imu, exercise: 7, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
  - {name: e8, source: physio-imu, exercise: 8, representation: {channels: [acc, gyr, mag]}, found_templates: 2}
continuous:
  enabled: true
  # the correct executions' factor sat at the lowest of the default grid on every subject
  onset_grid: [0.2, 0.3, 0.4, 0.5, 0.6]
  # a second operating point of own templates and leave one exercise out: factors chosen
  # by the F1 less the detections per execution on exercises without a template (1: one
  # such detection weighs about as much as a missed execution)
  unknown_alarm_weight: 1.0
  # the whole-template-session protocol: each template's factor also by how closely the
  # person's other executions of its type match it (its spread, to one of these powers)
  spread_exponents: [0.0, 0.5, 1.0]
folds:
  n: 5
  seed: 1
reference: medoid
cma:
  iterations: 100
  seed: 1
  seeds: 1  # one search per fold (the default study measures the spread over seeds)
scoring:
  fractions: [0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  diagonal_weight: 2.0
latency:
  fold: 0
  repeats: 1
  reference_lengths: [100, 200]
figures:
  example_fraction: 1.0
