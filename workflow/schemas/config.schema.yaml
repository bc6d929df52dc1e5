$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the wooedtw benchmark study (see config/README.md).
type: object
additionalProperties: false
properties:
  publish_dir:
    type: string
    description: Folder that 'snakemake publish' copies each action's tables and figures into.
    default: reports
  uiprmd_path:
    type: string
    description: Folder of the UI-PRMD data; used by ui-prmd actions without a path.
    default: ../shared/data/ui-prmd
  actions:
    type: array
    description: Motor actions to study, each with its own data, folds, weights, figures and tables (results/<name>/). A list, so that a --configfile with its own list replaces the default one.
    minItems: 1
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
          enum: [synthetic, ui-prmd, bvh, table]
          description: Where the recordings come from.
          default: synthetic
        synth:
          type: object
          description: Settings of the synthetic squat generator (wooedtw.synth.SquatConfig fields).
          default: {}
        path:
          type: string
          description: Data folder (ui-prmd, bvh) or table file (table).
          default: ""
        movement:
          type: string
          pattern: "^m[0-9][0-9]$"
          description: UI-PRMD movement code (m01 deep squat, m03 inline lunge, m05 sit to stand).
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
          exclusiveMinimum: 0
          description: Frames per second (ui-prmd default 100, table required).
          default: 100
        euler:
          type: string
          pattern: "^([XYZ]{3}|[xyz]{3})$"
          description: Euler convention of the UI-PRMD angle triples (scipy notation).
          default: YXZ
        max_gap:
          type: integer
          minimum: 0
          description: Longest run of missing frames that is interpolated.
          default: 30
        thresholds:
          type: object
          additionalProperties: false
          description: Segments from the pelvis height (ui-prmd).
          default: {}
          properties:
            leave: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1, description: Height-drop share that ends the preparation.}
            bottom: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.9, description: Height-drop share that starts 'is down'.}
            baseline_s: {type: number, exclusiveMinimum: 0, default: 0.3, description: Seconds at the start that give the standing height.}
            smooth_frames: {type: integer, minimum: 1, default: 5, description: Moving-average window of the height.}
  folds:
    type: object
    additionalProperties: false
    description: Subject-grouped k-fold split.
    default: {n: 5, seed: 1}
    properties:
      n: {type: integer, minimum: 2, default: 5, description: Number of folds.}
      seed: {type: integer, minimum: 1, default: 1, description: Seed of the subject shuffle.}
  ablation:
    type: boolean
    description: Score the whole ablation grid (weights uniform / variance / CMA-ES optimised for each recursion x recursion plain / diagonal penalty / path-length weighting / symmetric2, and WOOE-DTW with the open end by D / (n + j)) instead of the paper's six methods; adds CMA-ES runs for three more recursions.
    default: false
  reference:
    type: string
    description: Reference per fold - 'medoid' (smallest summed offline-DTW cost to the other training recordings) or a recording id.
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
      diagonal_weight: {type: number, exclusiveMinimum: 0, default: 2.0, description: Diagonal penalty of oe-diagonal (Dixon uses 2).}
  latency:
    type: object
    additionalProperties: false
    description: Per-frame latency measurement.
    default: {}
    properties:
      fold: {type: integer, minimum: 0, default: 0, description: Fold whose reference and test recordings are timed.}
      repeats: {type: integer, minimum: 1, default: 3, description: Repeats over the test recordings.}
      reference_frames:
        type: array
        items: {type: integer, minimum: 2}
        description: Reference lengths of the update-vs-length curve.
        default: [100, 200, 400, 600, 800, 1000]
  figures:
    type: object
    additionalProperties: false
    description: Figures.
    default: {}
    properties:
      example_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0, description: Fraction observed in the example alignment (Fig. 3).}
