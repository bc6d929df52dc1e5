# The live-sessions study on UI-PRMD (docs/live.md): the per-action study of m01, m03 and m05
# (as config/ui-prmd.yaml), then continuous sessions of every test subject strung from their
# own repetitions, and the monitor built from training subjects only.
#   snakemake --cores 2 --configfile config/sessions.yaml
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
sessions:
  enabled: true
  mirror: [m03]
  # per movement, the sessions followed by a monitor of the other movements only: what it
  # does with a movement it has no template of (docs/open-set.md)
  leave_one_out: true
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
