# The assessment study on the default synthetic squats (docs/assessment.md): the paper-scale
# study, then the same 49 subjects' faulty squats (too shallow, knees caving in, heels
# lifting, trunk falling forward; two each), judged on test subjects only. Subjects have
# one to three correct squats, so the personal reference runs with k = 1 only.
#   snakemake --cores 2 --configfile config/assessment-squat.yaml
assessment:
  enabled: true
  name: assessment-squat
  settings:
    personal: [1]
