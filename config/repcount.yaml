# Camera pose (docs/camera-pose.md): MediaPipe landmarks of the 102 RepCount-A test videos
# with every repetition marked (../shared/data/repcount-pose). Repetitions back to back,
# counted by the repetition counter with templates from the other fold's videos
# (test_cv_fold) and from each video's own first repetition; a PC1-peaks baseline beside.
# Every protocol with the counter's rejection (its defaults) and without it (rejection off:
# the counter before it); counter: {max_cost: 0, max_travel: 0, min_repeats: 1} runs only
# the latter.
#   snakemake --cores 2 --configfile config/repcount.yaml
publish_dir: reports
actions: []
counting:
  enabled: true
  name: repcount
  landmarks: ../shared/data/repcount-pose/test_poses_f16.npz.xz
  annotations: ../shared/data/repcount-pose/repcount_a_annotations.csv
  frame_rate: 30.0  # not stated; about 24-30 fps
  templates_per_action: 3
  filler_grid: [1.5, 2.0, 2.5, 3.0, 4.0]
