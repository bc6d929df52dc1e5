# A tiny smoke run (seconds): few synthetic recordings, few CMA-ES iterations.
# Its own folders, so that it never overwrites a default run's results/squat/.
results: results-tiny
logs: logs-tiny
actions:
  - name: squat
    source: synthetic
    synth:
      n_subjects: 6
      n_recordings: 9
folds:
  n: 3
  seed: 1
reference: medoid
cma:
  iterations: 4
  seed: 1
  seeds: 2  # two searches per fold: the spread over seeds, tested
scoring:
  fractions: [0.25, 0.5, 0.75, 1.0]
  diagonal_weight: 2.0
latency:
  fold: 0
  repeats: 1
  reference_lengths: [100, 200]
figures:
  example_fraction: 1.0
