# The paper-scale synthetic squat study (the embedded default: no download).
# Every key is explained in config/README.md and validated against
# workflow/schemas/config.schema.yaml before any job runs.
actions:  # a list: a --configfile with its own list replaces this one
  - name: squat
    source: synthetic
    synth: {}  # SquatConfig overrides; {} = 95 recordings of 49 subjects at 120 Hz
folds:
  n: 5
  seed: 1
reference: medoid
cma:
  iterations: 300
  popsize: 12
  parents: 6
  sigma0: 0.02
  x0: 1.0
  seed: 1
  seeds: 3  # searches per fold (seeds 1, 2, 3): the spread over seeds
  dtype: float32
scoring:
  fractions: [0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  diagonal_weight: 2.0
latency:
  fold: 0
  repeats: 3
  reference_lengths: [100, 200, 400, 600, 800, 1000]
figures:
  example_fraction: 1.0
