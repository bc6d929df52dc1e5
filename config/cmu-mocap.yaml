# Real continuous motion capture (docs/own-recordings.md): the CMU sessions of subject 13
# (mocap6: jumping jacks, twists, arm circles, toe touches, knee raises of either leg,
# squats, jogging, one after another without rest; ASF/AMC at 120 fps, 31 bones). Its
# labels mark segments, not repetitions: the repetitions inside each segment of the three
# exercises with templates are found by a signal (the root's height for squats, each
# knee's for knee raises, the hands' for jumping jacks). Templates from one session (each
# of the two that hold all three exercises in turn), the other sessions followed by the
# monitor with its defaults.
#   snakemake --cores 2 --configfile config/cmu-mocap.yaml
publish_dir: reports
actions: []
recordings:
  enabled: true
  name: cmu-mocap
  format: asf-amc
  path: ../shared/data/cmu-mocap6-s13/amc
  segments: ../shared/data/cmu-mocap6-s13/labels/segments.csv
  annotation_format:
    first_frame: 1
    end: inclusive
    columns: [recording=sequence, label=action, start=first_frame_120fps, end=last_frame_120fps]
  repetition_signals:
    Squat: {preset: root height}
    KneeRaise: {markers: [lfemur], axis: y, direction: rise, side: either}
    JumpJack: {markers: [lhand, rhand], axis: y, direction: rise}
  signals:
    Squat: {preset: root height}
    KneeRaise: {markers: [lfemur], axis: y, direction: rise, side: either}
    JumpJack: {markers: [lhand, rhand], axis: y, direction: rise}
  body_parts: {Squat: legs, KneeRaise: legs, JumpJack: arms}
  protocol:
    templates: ["13_29", "13_30"]  # quoted: YAML reads 13_29 as the number 1329
    mirror: [KneeRaise]
