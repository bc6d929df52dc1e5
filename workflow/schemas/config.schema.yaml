$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the wooedtw benchmark study (see config/README.md).
type: object
additionalProperties: false
properties:
  results:
    type: string
    pattern: "^[^{}]+$"
    description: Folder (relative to the working directory) of the run's tables and figures, results/<action>/ and results/<study>/; a config of its own data sets its own folder (config/tiny.yaml, results-tiny), so that its run leaves another config's results untouched.
    default: results
  logs:
    type: string
    pattern: "^[^{}]+$"
    description: Folder of the rules' log files (logs/<rule>/...); a config with its own results folder sets its own logs folder too (config/tiny.yaml, logs-tiny).
    default: logs
  publish_dir:
    type: string
    description: Folder that 'snakemake publish' copies each action's tables and figures into.
    default: reports
  publish_overwrite:
    type: boolean
    description: Let 'snakemake publish' replace published parts that another configuration made (each part's published.json names the config files that made it); off, it refuses with one line.
    default: false
  uiprmd_path:
    type: string
    description: Folder of the UI-PRMD data; used by ui-prmd actions without a path.
    default: ../shared/data/ui-prmd
  physio_path:
    type: string
    description: Folder of the Physical Therapy Exercises Dataset (physio-imu); used by physio-imu actions without a path.
    default: ../shared/data/physio-imu
  actions:
    type: array
    description: Motor actions to study, each with its own data, folds, weights, figures and tables (results/<name>/). A list, so that a --configfile with its own list replaces the default one; empty only where the recordings study runs alone.
    default: [{name: squat, source: synthetic}]
    items:
      type: object
      additionalProperties: false
      required: [name, source]
      properties:
        name:
          type: string
          pattern: "^[A-Za-z0-9_-]+$"
          description: Name of the action (folder under results/).
          default: squat
        source:
          type: string
          enum: [synthetic, ui-prmd, c3d, asf-amc, bvh, table, imu-table, physio-imu]
          description: Where the recordings come from.
          default: synthetic
        synth:
          type: object
          additionalProperties: false
          description: "Settings of the synthetic squat generator (wooedtw.data.synth.SquatConfig; generated from it). Durations are seconds at tempo 1, angles degrees; a [low, high] pair is the range of a uniform draw (per subject or per repetition)."
          default: {}
          properties:
            n_subjects: {type: integer, default: 49, description: number of subjects}
            n_recordings: {type: integer, default: 95, description: number of recordings; every subject has at least one}
            frame_rate: {type: number, default: 120.0, description: frames per second}
            seed: {type: integer, default: 20260517, description: seeds every random choice}
            preparation_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.4, 1.0], description: seconds standing before the descent}
            down_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.9, 1.4], description: seconds of the descent}
            bottom_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.1, 0.6], description: seconds held at the bottom}
            up_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.8, 1.3], description: seconds of the ascent}
            wrapup_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.3, 0.8], description: seconds standing after the ascent}
            tempo: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.75, 1.35], description: 'a subject''s factor on every duration'}
            rep_jitter: {type: number, default: 0.12, description: relative sd of each duration from one repetition to the next}
            depth: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.7, 1.0], description: 'a subject''s share of the full squat depth'}
            depth_jitter: {type: number, default: 0.04, description: relative sd of the depth from one repetition to the next}
            knee_deg: {type: number, default: 145.0, description: degrees of knee flexion at full depth}
            hip_deg: {type: number, default: 125.0, description: degrees of hip flexion (thigh against pelvis) at full depth}
            pelvis_tilt_deg: {type: number, default: 35.0, description: degrees of forward tilt of the pelvis at full depth}
            ankle_deg: {type: number, default: 30.0, description: degrees of ankle dorsiflexion at full depth}
            spine_deg: {type: number, default: 18.0, description: degrees of spine flexion and of chest flexion at full depth (each)}
            lean: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.7, 1.3], description: 'a subject''s factor on the trunk''s lean'}
            stance_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [4.0, 18.0], description: 'hip abduction, degrees (stance width)'}
            toe_out_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.0, 20.0], description: 'hip external rotation, degrees (toes out)'}
            pause_probability: {type: number, default: 0.5, description: 'chance of a pause in the descent, and again in the ascent'}
            pause_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.15, 0.6], description: seconds a pause lasts}
            head_deg: {type: number, default: 30.0, description: degrees of head motion unrelated to the squat (amplitude)}
            hand_deg: {type: number, default: 70.0, description: degrees of hand (wrist) motion unrelated to the squat (amplitude)}
            sway_deg: {type: number, default: 1.5, description: degrees of postural sway of every joint (amplitude)}
            noise_deg: {type: number, default: 0.7, description: 'sensor noise, degrees (sd of a rotation per joint, frame)'}
            sign_flip_probability: {type: number, default: 0.3, description: 'chance a joint''s quaternions flip sign in places'}
            gap_probability: {type: number, default: 0.25, description: chance of an occlusion gap (missing frames) in a recording}
            gap_frames: {type: array, items: {type: integer}, minItems: 2, maxItems: 2, default: [3, 12], description: frames an occlusion gap lasts}
            max_gap: {type: integer, default: 30, description: longest gap (frames) that is filled by interpolation}
            incorrect_reps: {type: integer, default: 2, description: incorrect repetitions per subject (correctness incorrect or both)}
            shallow_share: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.35, 0.6], description: 'too shallow: share of own depth'}
            valgus_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [15.0, 30.0], description: 'knees cave in: thigh adduction, deg'}
            heel_lift_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [20.0, 35.0], description: 'heels lift: plantarflexion, deg'}
            trunk_forward_deg: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [20.0, 35.0], description: 'trunk falls forward: degrees at depth'}
        path:
          type: string
          description: Data folder (ui-prmd, c3d, asf-amc, bvh) or table file (table).
          default: ""
        movement:
          type: string
          pattern: "^m[0-9][0-9]$"
          description: UI-PRMD movement code (m01 deep squat, m03 inline lunge, m05 sit to stand, m06 standing active straight leg raise, m07 standing shoulder abduction, ...).
          default: m01
        joints:
          type: array
          items: {type: string}
          description: Joints to keep, by name, in this order (default - the reader's selection).
          default: []
        joint_map:
          type: object
          additionalProperties: {type: string}
          description: BVH joint names to the action's skeleton names.
          default: {}
        segments:
          type: array
          items: {type: string}
          minItems: 2
          description: Ordered segment names of the motor action.
          default: [preparation, going down, is down, going up, wrap-up]
        frame_rate:
          type: number
          maximum: 100000
          minimum: 0
          description: "Frames per second where the files say none, or to use instead of theirs (0 - the file's, or the format's usual one: ui-prmd 100, Kinect 30, asf-amc 120; table needs one)."
          default: 0
        euler:
          type: string
          pattern: "^([XYZ]{3}|[xyz]{3})$"
          description: Euler convention of the UI-PRMD angle triples (scipy notation).
          default: YXZ
        max_gap:
          type: integer
          maximum: 100000
          minimum: 0
          description: Longest run of missing frames that is interpolated.
          default: 30
        signal:
          type: object
          additionalProperties: false
          description: The signal whose excursion from rest gives the segments (ui-prmd; wooedtw.data.segmenting.SegmentSignal). Empty - the pelvis preset (mean height of LASI, RASI, LPSI, RPSI, dropping). Name exactly one of markers, distance or angle.
          default: {}
          properties:
            preset: {type: string, enum: [pelvis], description: Start from a named signal; the other keys override it.}
            markers: {type: array, items: {type: string}, minItems: 1, description: Plug-in Gait markers whose mean position along axis is the signal (mm).}
            axis: {type: string, enum: [x, y, z], description: Axis of the markers (z is vertical). Default z.}
            distance: {type: array, items: {type: string}, minItems: 2, maxItems: 2, description: Two markers whose distance is the signal (mm).}
            angle: {type: string, description: A segment of the angle files (e.g. Right shoulder) whose component is the signal (degrees).}
            component: {type: string, enum: [Y, X, Z], description: "Which angle of the segment's (Y, X, Z) triple. Default Y."}
            direction: {type: string, enum: [drop, rise, auto], description: How the signal leaves rest; auto - the direction in which the median recording moves further (one for the whole data set). Default auto, drop for the pelvis preset.}
            side: {type: string, enum: [fixed, either], description: either - per recording, whichever of the signal and its left/right mirror moves further (movements done with either limb). Default fixed.}
            min_range: {type: number, maximum: 1000000, minimum: 0, description: Smallest excursion from rest that counts as movement, in the signal's units; below it a recording is refused. Default 30 mm for markers, 10 degrees for angles.}
        min_share:
          type: number
          exclusiveMinimum: 0
          maximum: 1
          description: Share of recordings that must be segmented (ui-prmd). 1 - any recording whose signal gives no segments stops ingestion; below 1 - up to that share is left out, each one reported in the log and in dataset.json.
          default: 1.0
        mirror_axes:
          description: How this action's joints mirror (wooedtw.data.mirroring) - one axis for every joint (x, y, z, none) or a table joint -> axis; the source's stated reflection (UI-PRMD, synthetic) or, where none is stated, the one estimated from the standing frames is the default.
          oneOf:
            - {type: string, enum: [x, y, z, none]}
            - {type: object, additionalProperties: {type: string, enum: [x, y, z, none]}}
          default: {}
        vectors:
          type: array
          items: {type: string}
          description: c3d - markers to align on as vector channels, each relative to the mean of the origin markers (what a file without angle outputs aligns on).
          default: []
        origin:
          type: array
          items: {type: string}
          description: c3d - the markers whose mean each of vectors is taken from.
          default: []
        root_height:
          type: boolean
          description: ui-prmd - a last channel holds the pelvis height (the pelvis markers' mean; the Kinect's spine base) as a vector channel, for the aligner and the monitor next to the rotations (a stream sends it by name, as vectors).
          default: false
        one_side:
          type: boolean
          description: A one-sided movement done with either limb - the recordings of the less common leading side are mirrored, so each meets a reference of its own side (wooedtw.data.sides; the side of every recording in the data set's manifest and the log).
          default: false
        sensor:
          type: string
          enum: [vicon, kinect]
          description: UI-PRMD sensor - the Vicon optical system (100 Hz, 39 segments, Plug-in Gait markers) or the Kinect (30 Hz, 22 joints; default joints KINECT_18, segments from the spine-base height).
          default: vicon
        features:
          type: object
          additionalProperties: false
          description: Derived features appended to the joints (wooedtw.data.features) - turning, a pseudo-joint per joint with its rotation over the last lag_s seconds, angle times gain (derivative DTW on rotations; causal).
          default: {}
          properties:
            turning:
              type: object
              additionalProperties: false
              description: Each joint's turning over the last lag_s seconds, its angle times gain.
              properties:
                lag_s: {type: number, maximum: 10, exclusiveMinimum: 0, default: 0.1, description: Seconds over which a joint's turning is measured.}
                gain: {type: number, maximum: 1000, exclusiveMinimum: 0, default: 4.0, description: Factor on the turning angle (its weight against the pose).}
                joints: {type: array, items: {type: string}, description: Joints that get a turning pseudo-joint (default - all).}
        exercise:
          type: integer
          maximum: 8
          minimum: 1
          description: The exercise of a physio-imu source (1-8).
          default: 1
        subjects:
          type: array
          items: {type: integer, maximum: 1000, minimum: 1}
          description: Subjects of a physio-imu source (default - all five).
          default: []
        found_templates:
          type: integer
          maximum: 10
          minimum: 0
          description: "physio-imu - how many more executions per type to take from each template session beside the annotated one (which has three per type), found from it by subsequence DTW (wooedtw.data.other_executions); with more than 0 the continuous study also runs the own-templates protocol with them (its session part, named whole template session)."
          default: 0
        representation:
          type: object
          description: "How a physio-imu source's inertial units become channels (wooedtw.data.imu.ImuRepresentation: channels per unit among orientation, acc, gyr, mag; filter; reference_unit; lowpass_hz; scales)."
          default: {}
        annotations: {type: string, default: "", description: "Whole recordings (any format but synthetic and physio-imu) - an annotation table of their executions (wooedtw.data.annotations); the action's data set is the executions of its label (docs/own-recordings.md)."}
        label: {type: string, default: "", description: "With annotations - the label whose executions are the action's (default - the action's name)."}
        annotation_format: {type: object, default: {}, description: "With annotations - how the table counts (AnnotationFormat - first_frame, end, columns, max_overlap, max_past_end_s)."}
        signals: {type: object, default: {}, description: "With annotations - per label the segment signal of its executions (default - the turn of the channel that turns most)."}
        options: {type: object, default: {}, description: "The format's own options (wooedtw.data.readers), e.g. imu-table acc_unit, asf-amc heading."}
        correctness:
          type: string
          enum: [correct, incorrect, both]
          description: Which executions to read (ui-prmd - its correct files, its incorrect ones, or both into one data set; synthetic - the generator's squats, its faulty ones, or both). Every recording then says whether it was done right.
          default: correct
        phase_rule:
          type: object
          additionalProperties: false
          description: The event rule on the segment signal's excursion from rest (ui-prmd).
          default: {}
          properties:
            leave: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1, description: Share of the excursion that ends the first segment (leaving rest) and starts the last (back at rest).}
            bottom: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.9, description: Share of the excursion that starts and ends the middle segment (at the extreme).}
            baseline_s: {type: number, maximum: 60, exclusiveMinimum: 0, default: 0.3, description: Seconds at the start whose median is the rest value.}
            smooth_frames: {type: integer, maximum: 1000, minimum: 1, default: 5, description: Moving-average window of the signal.}
  continuous:
    type: object
    additionalProperties: false
    description: The real continuous sessions study (docs/continuous.md) on top of the per-action study of physio-imu actions - MTMM-DTW's protocol (each subject's own templates), the population protocol (templates and weights from the other subjects) and leave one exercise out, with plain SPRING beside.
    default: {}
    properties:
      enabled: {type: boolean, default: false, description: Run the continuous sessions study.}
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: continuous, description: "Folder of its results (results/<name>/, published to <publish_dir>/<name>/)."}
      actions: {type: array, items: {type: string}, default: [], description: "Actions of the study (default - every physio-imu action)."}
      recursion: {type: string, enum: [plain, plw], default: plain, description: "The population templates' recursion, with the per-action study's CMA-ES weights optimised for it."}
      onset_grid: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, default: [0.3, 0.4, 0.5, 0.6], description: "The onset factors, one per execution type, are chosen from these on the other subjects' sessions (leave one subject out)."}
      spring_grid: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, default: [0.1, 0.2, 0.3, 0.4], description: "The one onset factor of plain SPRING is chosen from these, the same way."}
      unknown_alarm_weight: {type: number, minimum: 0, maximum: 10, default: 0.0, description: "The own-templates onset factors maximise the training subjects' detection F1 less this times their detections per execution with the session's own exercise's templates left out (leave one exercise out, where every detection is a false alarm), as a second pair of rows beside the factors by F1 alone; 1 - one such detection weighs about as much as a missed execution (which lowers the F1 by about 1 / executions); 0 - no second pair."}
      spread_exponents: {type: array, items: {type: number, minimum: 0, maximum: 4}, default: [], description: "The whole-template-session protocol (session part) - each template's onset factor is its type's times its spread (its siblings' largest ratio against it over the median of its type's, wooedtw.live.spread) to the power of one of these, chosen leave one subject out after the types' factors; empty - one factor per type."}
      monitor: {type: object, default: {}, description: "wooedtw.live.MonitorConfig settings of the study's monitors (validated as sessions.monitor)."}
  recordings:
    type: object
    additionalProperties: false
    description: "The continuous study on anyone's own recordings (docs/own-recordings.md) - whole recordings of any format and an annotation table become executions and sessions with frame truth; templates from named recordings (as wooedtw templates-from makes them) followed on the same subject's other sessions with the monitor's defaults."
    default: {}
    properties:
      enabled: {type: boolean, default: false, description: Run the recordings study.}
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: recordings, description: "Folder of its results (results/<name>/, published to <publish_dir>/<name>/)."}
      format: {type: string, enum: [ui-prmd, c3d, asf-amc, bvh, table, imu-table, physio-imu, landmarks], default: asf-amc, description: "The recordings' format (wooedtw.data.readers)."}
      path: {type: string, default: "", description: "The recordings - a file, a folder (every file of the format below it) or a manifest CSV (path, optional subject and frame_rate)."}
      annotations: {type: string, default: "", description: "An annotation table of the executions (recording, start, end, label, optional type and side; frames or start_s / end_s seconds)."}
      segments: {type: string, default: "", description: "Instead of annotations - a table of labelled segments (bouts of an exercise), split into repetitions by repetition_signals (wooedtw.data.repetitions)."}
      repetition_signals: {type: object, default: {}, description: "Per label of the segments its signal (SegmentSignal settings, e.g. {markers: [lfemur], axis: y, direction: rise, side: either}); labels without one are left out."}
      repetition_rule: {type: object, default: {}, description: "RepetitionRule settings (height, prominence, min_gap_s, leave, rest)."}
      annotation_format: {type: object, default: {}, description: "How the annotation (or segment) table counts - AnnotationFormat settings (first_frame 0 or 1, end exclusive or inclusive, columns as ours=theirs, max_overlap, max_past_end_s)."}
      reading: {type: object, default: {}, description: "ReadOptions settings every format takes (frame_rate, units, subject, subject_pattern, joints, max_gap)."}
      options: {type: object, default: {}, description: "The format's own options (asf-amc skeleton, heading; c3d vectors, origin; imu-table representation and units; ...)."}
      signals: {type: object, default: {}, description: "Per label the segment signal of its executions (default - the turn of the channel that turns most)."}
      protocol:
        type: object
        additionalProperties: false
        default: {}
        description: How templates are made (wooedtw.study.recordings.Protocol).
        properties:
          templates: {type: array, items: {type: string}, default: [], description: "The recordings templates come from, one run each, tested on the same subject's other sessions (default - each subject's first recording)."}
          use: {type: string, default: first, description: "Which of their executions become templates - first (of each type), first:K, all."}
          weights: {type: string, enum: [consistency, movement, uniform], default: consistency, description: "Joint weights (wooedtw.live.own)."}
          mirror: {type: array, items: {type: string}, default: [], description: Actions also met done with the other limb.}
      body_parts: {type: object, additionalProperties: {type: string, minLength: 1}, default: {}, description: "The body part each label moves (e.g. {Squat: legs, KneeRaise: legs, JumpJack: arms}) - leave one exercise out once more with only the templates of the other exercises moving the same part (the confusable ones); labels without a part are left out of it."}
      monitor: {type: object, default: {}, description: "wooedtw.live.MonitorConfig settings of the study's monitors (default - the monitor's defaults)."}
  counting:
    type: object
    additionalProperties: false
    description: "The counting study (docs/camera-pose.md) - repetitions counted back to back in camera-pose videos by wooedtw.live.counter, templates from the other fold's videos and from each video's own first repetition, beside a PC1-peaks baseline; and movement the counter was not shown - stretches with no repetition, and each video counted with every other action's templates (leave one action out)."
    default: {}
    properties:
      enabled: {type: boolean, default: false, description: Run the counting study.}
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: counting, description: "Folder of its results (results/<name>/, published to <publish_dir>/<name>/)."}
      landmarks: {type: string, default: "", description: "The videos' landmarks - a file or folder the landmarks reader takes (.npy, .npz, .npz.xz, .csv, .jsonl)."}
      annotations: {type: string, default: "", description: "A table with columns video, action, fold (or test_cv_fold), cycle_starts, cycle_ends (frames, space-separated, inclusive)."}
      frame_rate: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 30.0, description: "The videos' frame rate where the files do not say."}
      templates_per_action: {type: integer, minimum: 0, maximum: 100, default: 3, description: "Templates per action from the other fold, the most central first repetitions (0 - all)."}
      filler_grid: {type: array, items: {type: number}, minItems: 1, default: [1.5, 2.0, 2.5, 3.0, 4.0], description: The filler costs tried on the other fold.}
      iou: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: Least IoU of a detected and a true repetition to match.}
      options: {type: object, default: {}, description: "The landmarks reader's options (representation positions or directions, dims, keep, min_visibility)."}
      counter: {type: object, default: {}, description: "wooedtw.live.counter.CounterConfig settings (filler is chosen from filler_grid); where they reject (max_cost, max_travel, min_repeats, negatives) every protocol also runs without the rejection (column rejection off)."}
  sessions:
    type: object
    additionalProperties: false
    description: The live-sessions study (docs/live.md) on top of the per-action study - continuous sessions of each test subject, monitors from training subjects only.
    default: {}
    properties:
      enabled: {type: boolean, default: false, description: Run the sessions study.}
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: live, description: "Folder of its results (results/<name>/, published to <publish_dir>/<name>/)."}
      actions: {type: array, items: {type: string}, default: [], description: Actions strung into the sessions (default - all).}
      mirror: {type: array, items: {type: string}, default: [], description: Actions whose mirrored execution (other leg or arm) the monitor also recognises.}
      leave_one_out: {type: boolean, default: false, description: "Also per action, the test subjects' sessions followed by a monitor of the other actions only (their templates, classifier and onset factors; nothing of the one left out) - protocols.csv's leave one movement out row and unknown.csv, false alarms per repetition left out. Runs the study about once more per action."}
      session:
        type: object
        additionalProperties: false
        description: "How sessions are strung together (wooedtw.data.sessions.SessionConfig; generated from it)."
        default: {}
        properties:
          seed: {type: integer, default: 1, description: 'Seed of every random choice (order, set sizes, idle lengths and motion).'}
          sets_per_action: {type: integer, default: 2, description: Sets of each action per session; sets are shuffled.}
          reps_per_set: {type: array, items: {type: integer}, minItems: 2, maxItems: 2, default: [2, 4], description: Smallest and largest number of repetitions in a set.}
          idle_within_set_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.5, 2.0], description: Ranges of the idle stretches between repetitions of a set and between sets.}
          idle_between_sets_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [2.0, 5.0], description: Ranges of the idle stretches between repetitions of a set and between sets.}
          lead_s: {type: number, default: 2.0, description: Still idle at the start and the end of a session.}
          transition_s: {type: number, default: 0.3, description: Interpolation on the rotation group from one piece's last pose to the next one's first.}
          restless_share: {type: number, default: 0.5, description: Share of the idle stretches (other than the lead) that are restless.}
          sway_deg: {type: number, default: 1.0, description: 'Amplitude of the sway of still idle, per joint.'}
          restless_deg: {type: number, default: 12.0, description: 'Amplitude of the slow perturbations of restless idle, trunk and arms.'}
      monitor:
        type: object
        additionalProperties: false
        description: "The monitor's settings (wooedtw.live.MonitorConfig; generated from it); each template's onset_factor is chosen from onset_grid on training subjects."
        default: {}
        properties:
          rest: {type: string, default: stillness, description: 'Where the person''s rest pose comes from. ''stillness'' (the default): only from `still_s` seconds held still (the stillness test below), at any time outside a repetition, renewed at each; until one is found the stream is compared relative to the templates'' own rest pose (their mean), so a stream that starts mid-exercise, or never stands still, is compared as it comes. ''start'': the first `calibration_s` seconds are taken as rest, whatever they hold (before_05''s rule).'}
          calibration_s: {type: number, default: 1.0, description: 'With ``rest: start``: seconds at the start of the stream taken as the rest pose.'}
          onset: {type: number, default: 0.3, description: 'How far a match must reach into the template before the repetition counts as begun: the first template frame whose distance from the template''s rest pose is this share of its largest (the movement is under way).'}
          onset_factor: {type: number, default: 0.5, description: 'Largest relative cost of that match: its accumulated cost over what a person standing still at rest would cost against the same template frames (0 a perfect match, 1 no better than not moving); a template''s own `Template.onset_factor` takes precedence.'}
          switch_ratio: {type: number, default: 0.8, description: 'While following, another variant takes over if its relative cost from the same start is below this share of the followed one''s.'}
          abort_factor: {type: number, default: 0.9, description: A followed repetition whose relative cost rises above this is abandoned without an event.}
          settle_s: {type: number, default: 0.5, description: 'Seconds the estimate must stay in the last segment before the repetition ends (UI-PRMD''s wrap-up phases last 0.45-0.5 s, median; F1 0.834 at 0.15 s, 0.966 at 0.5 s on its sessions, docs/live.md).'}
          end_progress: {type: number, default: 0.8, description: A repetition also ends when the estimate is past this share of the template and no joint has turned faster than `still_deg_s` for `settle_s` (the person is back at rest while the estimate lags behind).}
          max_length: {type: number, default: 3.0, description: A repetition longer than this many times its template is abandoned.}
          stall_s: {type: number, default: 0.4, description: 'A followed repetition is abandoned (no event) when no joint has turned faster than `still_deg_s` for `stall_s` seconds while the estimate is short of `stall_share` of the way to the template''s peak (the frame farthest from its rest): the person stands still in a new pose (a change of stance between exercises looks like a movement begun, but a repetition does not halt before its peak); the still pose becomes the rest pose.'}
          stall_share: {type: number, default: 0.45, description: 'A followed repetition is abandoned (no event) when no joint has turned faster than `still_deg_s` for `stall_s` seconds while the estimate is short of `stall_share` of the way to the template''s peak (the frame farthest from its rest): the person stands still in a new pose (a change of stance between exercises looks like a movement begun, but a repetition does not halt before its peak); the still pose becomes the rest pose.'}
          still_s: {type: number, default: 0.25, description: 'While no repetition is followed, every `still_s` seconds in which no joint turns faster than `still_deg_s` degrees per second make the mean pose of those seconds the new rest pose (people change how they stand between exercises).'}
          still_deg_s: {type: number, default: 30.0, description: 'While no repetition is followed, every `still_s` seconds in which no joint turns faster than `still_deg_s` degrees per second make the mean pose of those seconds the new rest pose (people change how they stand between exercises).'}
          still_lag_s: {type: number, default: 0.1, description: 'The stillness test''s speeds are each joint''s turn over this many seconds (at least one frame), not from one frame to the next: a frame-to-frame turn grows with the frame rate for the same jitter (at 120 fps on 31 bones of a motion capture the quietest quarter second of a session still had a joint at 78-149 deg/s frame to frame, 32-78 over 0.1 s), so one `still_deg_s` holds at 25 and at 120 fps.'}
          detector: {type: string, default: movement, description: 'Joint weights of the detector: how far each joint moves in the template (''movement''), or that times the template''s own (CMA-ES) weights (''weighted''), for data whose templates carry large non-functional motion (the synthetic squats'' head and hands); on UI-PRMD ''movement'' detects better (docs/live.md).'}
          type_cost: {type: number, default: 0.3, description: 'Where an action''s templates show execution types (correct, too fast, ...), a repetition gets the type of the template with the least ``|log(n / m)| + type_cost * log(c)``: n and m the repetition''s and the template''s frames (the tempo, which DTW is blind to), c the DTW cost of the repetition against it (the shape and amplitude); 0 names it by duration alone. The default is the one chosen on the physiotherapy sessions (docs/continuous.md).'}
          end: {type: string, default: own, description: 'Where a repetition''s event ends. ''own'' (the default): at the repetition''s own end (where the estimate entered the template''s last segment plus that segment''s length at the repetition''s tempo), and matches that began after it are kept, so the next repetition (the other leg''s raise, begun while this one settled) is followed from its start; a match must also take at least ``1 / max_length`` of the template frames it covers in stream frames. ''settled'': at the frame the end was decided (`settle_s` later), no match reaching back before it (before_05''s rule).'}
          classifier: {type: string, default: 'on', description: 'What the `ActionClassifier` (where the templates file has one) may do. ''on'' (the default): the classifier alone names the action, wherever its most probable action differs from the followed template''s; ''evidence'': only where it names another action with probability at least `classifier_confidence` (otherwise every template''s match may take over); ''off'': never (the templates'' matches alone decide). Measured where a classifier is fit (docs/own-recordings.md): on UI-PRMD''s sessions F1 0.977 (on), 0.974 (evidence at 0.6), 0.971 (at 0.8), action accuracy 0.73 without it; on CMU mocap with one session''s classifier 17 of 17 repetitions and no false alarm (on), 15 and 1 (evidence at 0.8), 17 and 1 (off).'}
          classifier_confidence: {type: number, default: 0.8, description: 'With ``classifier: evidence``, the probability at or above which the classifier overrides the template match.'}
          reject_factor: {type: number, default: 3.0, description: 'A repetition whose whole-body cost (every channel weighted alike) is more than this many times its template''s yardstick, the spread of the action''s own executions in the template recordings (`wooedtw.live.open_set`), is not that action: it is no event (`Monitor.rejected` keeps it, `FrameResult.rejected` says so on the frame it ends); 0 rejects nothing, nor does a template without `Template.own_costs`. The default is measured in docs/open-set.md.'}
      recursion: {type: string, enum: [plain, plw], default: plain, description: "The follower's recursion - plain OE-DTW or path-length weighting - each with the CMA-ES weights optimised for it (weights-cma-plain.json, weights-cma.json)."}
      onset_grid: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, default: [0.4, 0.5, 0.6], description: "The onset factors each template's is chosen from, on the training subjects' sessions (best pooled F1, then label agreement)."}
      spring_grid: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, default: [0.2, 0.3, 0.4, 0.5, 0.6], description: "The thresholds plain SPRING's one threshold for all templates is chosen from."}
      turning: {type: boolean, default: false, description: "Followers on pose and turning (extensions.turning settings; each fold's CMA-ES weights of weights-cma-turning-plain.json, made here if missing); the detector stays on the pose."}
      assess: {type: boolean, default: false, description: "Sessions mix correct and incorrect repetitions (results/<action>/incorrect, as for the assessment study) and the monitor judges each one; the tables gain correctness accuracy on matched repetitions."}
  assessment:
    type: object
    additionalProperties: false
    description: The assessment study (docs/assessment.md) on top of the per-action study - correct vs incorrect repetitions of the test subjects, assessors from training subjects only.
    default: {}
    properties:
      enabled: {type: boolean, default: false, description: Run the assessment study.}
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: assessment, description: "Folder of its results (results/<name>/, published to <publish_dir>/<name>/)."}
      actions: {type: array, items: {type: string}, default: [], description: Actions assessed (default - all); each needs incorrect executions (ui-prmd - its incorrect files; synthetic - the generator's faulty squats).}
      mirror: {type: array, items: {type: string}, default: [], description: Actions whose mirrored execution (other leg or arm) is aligned to the mirrored reference.}
      min_share: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9, description: Share of the incorrect recordings that must be segmented; the rest are left out and named in the log and dataset.json.}
      axes: {type: object, default: {}, description: "Per action, words for a joint's x, y, z rotation components in feedback (default - UI-PRMD [abduction, flexion, rotation], synthetic [flexion, twist, abduction])."}
      settings:
        type: object
        additionalProperties: false
        description: "Settings of the assessment study (wooedtw.study.assessment.AssessmentConfig; generated from it)."
        default: {}
        properties:
          prefixes: {type: array, items: {type: number}, default: [0.5, 0.75], description: 'decide early, at these shares of a rep'}
          personal: {type: array, items: {type: integer}, default: [1, 3], description: k correct repetitions of the person as reference}
          seed: {type: integer, default: 1, description: which repetitions make a personal reference; the classifier's seed}
          feedback_sample: {type: integer, default: 6, description: incorrect test repetitions per action in the feedback plot}
          c_grid: {type: array, items: {type: number}, default: [0.01, 0.1, 1.0], description: 'logistic regressions'' C, by grouped CV on training'}
      animate: {type: integer, maximum: 100, minimum: 0, default: 2, description: "GIFs per action (results/<name>/animations/) of the feedback-check sample: the recording beside its reference under OE-DTW and WOOE-DTW, deviating joints in red; 0 - none."}
  folds:
    type: object
    additionalProperties: false
    description: Subject-grouped k-fold split.
    default: {n: 5, seed: 1}
    properties:
      n: {type: integer, maximum: 100, minimum: 2, default: 5, description: Number of folds.}
      seed: {type: integer, maximum: 2147483647, minimum: 1, default: 1, description: Seed of the subject shuffle.}
  ablation:
    type: boolean
    description: Score the whole ablation grid (weights uniform / variance / CMA-ES optimised for each recursion x recursion plain / diagonal penalty / path-length weighting / symmetric2, and WOOE-DTW with the open end by D / (n + j)) instead of the paper's six methods; adds CMA-ES runs for three more recursions.
    default: false
  extensions:
    type: object
    additionalProperties: false
    description: The paper's future work as methods of the ablation grid (needs ablation - true) - derivative features (turning), the online band, several references (k-medoids, k = 3 and 5), a PCA pose; each on oe-cma and wooe. Adds CMA-ES runs for turning (plain, plw).
    default: {enabled: false, turning: {lag_s: 0.1, gain: 4.0}, pca: {components: 8}, band: {speed: 1.5, width: 0.05}}
    properties:
      enabled: {type: boolean, default: false, description: Score the extensions.}
      turning:
        type: object
        additionalProperties: false
        default: {lag_s: 0.1, gain: 4.0}
        description: The turning pseudo-joints (wooedtw.data.features.with_turning).
        properties:
          lag_s: {type: number, maximum: 10, exclusiveMinimum: 0, default: 0.1, description: Seconds over which a joint's turning is measured.}
          gain: {type: number, maximum: 1000, exclusiveMinimum: 0, default: 4.0, description: Factor on the turning angle (its weight against the pose).}
      pca:
        type: object
        additionalProperties: false
        default: {components: 8}
        description: The PCA pose (wooedtw.data.features.PosePCA), fit per fold on the training recordings.
        properties:
          components: {type: integer, maximum: 1000, minimum: 1, default: 8, description: Principal components kept.}
      band:
        type: object
        additionalProperties: false
        default: {speed: 1.5, width: 0.05}
        description: The online band (wooedtw.Band) - tempo ratio allowed either way and slack as a share of the reference; the typical length is the fold's median training length.
        properties:
          speed: {type: number, maximum: 100, minimum: 1, default: 1.5, description: Largest tempo ratio allowed either way.}
          width: {type: number, maximum: 10, minimum: 0, default: 0.05, description: Slack around the band as a share of the reference's frames.}
  reference:
    type: string
    description: Reference per fold - 'medoid' (smallest summed offline-DTW cost to the other training recordings), 'medoid-normalised' (each pair's cost divided by its path length, so short recordings are not favoured) or a recording id.
    default: medoid
  cma:
    type: object
    additionalProperties: false
    description: CMA-ES optimisation of the joint weights (the paper's settings by default).
    default: {}
    properties:
      iterations: {type: integer, minimum: 1, default: 300, description: Generations.}
      popsize: {type: integer, minimum: 2, default: 12, description: Offspring per generation.}
      parents: {type: integer, minimum: 1, default: 6, description: Parents (CMA_mu).}
      sigma0: {type: number, exclusiveMinimum: 0, default: 0.02, description: Initial step size.}
      x0: {type: number, minimum: 0, default: 1.0, description: Initial weight of every joint.}
      seed: {type: integer, minimum: 1, default: 1, description: pycma seed (0 would mean 'from the clock').}
      seeds: {type: integer, minimum: 1, maximum: 100, default: 1, description: "CMA-ES searches per fold, seeded seed, seed + 1, ...: the first gives the tables' mean and the weights every later step uses; all of them give the spread over seeds (summary.csv's sd_seeds, seeds.csv)."}
      dtype: {type: string, enum: [float32, float64], default: float32, description: Precision of the batch evaluator.}
      fractions:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        description: Prefix fractions of the fitness (default - the scoring fractions).
        default: []
  scoring:
    type: object
    additionalProperties: false
    description: Scoring of the six methods.
    default: {}
    properties:
      fractions:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 1
        description: Fractions of the input observed.
        default: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0]
      diagonal_weight: {type: number, maximum: 1000, exclusiveMinimum: 0, default: 2.0, description: Diagonal penalty of oe-diagonal (Dixon uses 2).}
  latency:
    type: object
    additionalProperties: false
    description: Per-frame latency measurement.
    default: {}
    properties:
      fold: {type: integer, maximum: 100, minimum: 0, default: 0, description: Fold whose reference and test recordings are timed.}
      repeats: {type: integer, maximum: 1000, minimum: 1, default: 3, description: Repeats over the test recordings.}
      reference_lengths:
        type: array
        items: {type: integer, maximum: 100000, minimum: 2}
        description: Reference lengths of the update-vs-length curve.
        default: [100, 200, 400, 600, 800, 1000]
  figures:
    type: object
    additionalProperties: false
    description: Figures.
    default: {}
    properties:
      example_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0, description: Fraction observed in the example alignment (Fig. 3).}
      segment_sample: {type: integer, maximum: 1000, minimum: 1, default: 12, description: Recordings drawn in the segment-signal figure (actions whose segments come from a signal).}
