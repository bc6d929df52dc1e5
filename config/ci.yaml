# The CI regression study (about a minute on 2 cores): synthetic squats, few CMA-ES
# iterations. Its summary is compared with tests/baselines/ci-squat.csv by
# `wooedtw regress` in .ci/run; see the README, "Quality regression in CI".
actions:
  - name: squat
    source: synthetic
    synth:
      n_subjects: 24
      n_recordings: 40
      seed: 4242
folds:
  n: 3
  seed: 1
reference: medoid
cma:
  iterations: 60
  seed: 1
  seeds: 1  # one search per fold: the baseline's
scoring:
  fractions: [0.2, 0.4, 0.6, 0.8, 1.0]
  diagonal_weight: 2.0
latency:
  fold: 0
  repeats: 1
  reference_lengths: [100]
figures:
  example_fraction: 1.0
