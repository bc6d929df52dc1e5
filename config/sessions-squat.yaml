# The live-sessions study on the default synthetic squats (one action): sessions of every
# test subject, the monitor from training subjects only (docs/live.md).
#   snakemake --cores 2 --configfile config/sessions-squat.yaml
sessions:
  enabled: true
  name: live-squat
  monitor:
    detector: weighted  # the synthetic templates' head and hands move a lot, to no purpose
