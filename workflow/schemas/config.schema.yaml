$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  lerojd workflow configuration. Defaults are set here (the one place they live); unknown keys are errors.
type: object
additionalProperties: false
properties:
  data:
    type: object
    additionalProperties: false
    default: {}
    properties:
      source:
        description: "synth: generate the embedded mini-VoD; vod: link a real View-of-Delft root"
        enum: [synth, vod]
        default: synth
      vod_root:
        description: "path to view_of_delft_PUBLIC (source: vod)"
        type: [string, "null"]
        default: null
      synth:
        type: object
        additionalProperties: false
        default: {}
        properties:
          frames: {type: integer, minimum: 20, default: 320, description: "frames generated"}
          seed: {type: integer, minimum: 0, default: 0, description: "generator seed"}
  split:
    type: object
    additionalProperties: false
    default: {}
    properties:
      method:
        description: "sequences: seeded draw of whole sequences; ranges: explicit frame-id ranges"
        enum: [sequences, ranges]
        default: sequences
      val_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.2}
      seed: {type: integer, minimum: 0, default: 0}
      max_step: {type: number, exclusiveMinimum: 0, default: 5.0, description: "ego jump (m) that starts a sequence"}
      ranges:
        description: "ranges method: inclusive [first, last] frame ids of train and val"
        type: [object, "null"]
        default: null
        additionalProperties: false
        properties:
          train: {type: array, items: {type: array, items: {type: integer}, minItems: 2, maxItems: 2}}
          val: {type: array, items: {type: array, items: {type: integer}, minItems: 2, maxItems: 2}}
  dedup:
    type: object
    additionalProperties: false
    default: {}
    properties:
      crop:
        description: "lidar-frame [x_min, y_min, x_max, y_max] kept before de-duplication; null keeps all"
        type: [array, "null"]
        items: {type: number}
        minItems: 4
        maxItems: 4
        default: [0.0, -25.6, 52.2, 25.6]
  thinout:
    type: object
    additionalProperties: false
    default: {}
    properties:
      strategies:
        type: array
        items: {enum: [random, knn, voxel]}
        uniqueItems: true
        default: [random, knn, voxel]
      denominators:
        description: "fractions 1/D to materialise, D = 2^k for k = 0..8"
        type: array
        items: {enum: [1, 2, 4, 8, 16, 32, 64, 128, 256]}
        uniqueItems: true
        default: [1, 2, 4, 8, 16, 32, 64, 128, 256]
      seed: {type: integer, minimum: 0, default: 0}
      voxel_size: {type: number, exclusiveMinimum: 0, default: 1.0, description: "voxel strategy cube edge (m)"}
      knn_radar_scans:
        description: "radar cloud knn matches lidar to: 5 scans (default, the detector's radar input) or 1 (the release)"
        enum: [1, 5]
        default: 5
      knn_empty_radar:
        description: "knn policy for a frame without radar points: random halving, or stop with an error"
        enum: [random, error]
        default: random
  figures:
    type: object
    additionalProperties: false
    default: {}
    properties:
      frame:
        description: "5-digit id of the frame the example figures show; null: the first test frame"
        type: [string, "null"]
        pattern: "^[0-9]{5}$"
        default: null
      thinout_denominators:
        type: array
        items: {enum: [1, 2, 4, 8, 16, 32, 64, 128, 256]}
        default: [1, 4, 16, 64, 256]
  model:
    type: object
    additionalProperties: false
    default: {}
    properties:
      config: {type: string, default: config/models/pointpillars.yaml, description: "detector configuration file"}
      scale: {enum: [small, paper], default: small}
  training:
    type: object
    additionalProperties: false
    default: {}
    properties:
      config:
        description: "training hyper-parameters, radar scans and augmentation (fields of lerojd.train_config.TrainConfig)"
        type: string
        default: config/train/small.yaml
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    default: [0]
  sstm:
    description: "single-stage trainings: R, L-f1, RL-f1, L-<strategy>-f<D>, RL-<strategy>-f<D>"
    type: array
    items: {type: string, pattern: "^(R|(L|RL)-f1|(L|RL)-(random|knn|voxel)-f(2|4|8|16|32|64|128|256))$"}
    uniqueItems: true
    default: [L-f1, RL-f1, R]
  evaluation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      recall_points: {enum: [11, 40], default: 11}
      regions:
        type: object
        default:
          entire: {}
          corridor: {x: [-4.0, 4.0], z: [null, 25.0], closed: true}
          sr: {z: [0.0, 30.0]}
          mr: {z: [30.0, 50.0]}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            x: {type: array, items: {type: [number, "null"]}, minItems: 2, maxItems: 2}
            z: {type: array, items: {type: [number, "null"]}, minItems: 2, maxItems: 2}
            closed: {type: boolean}
