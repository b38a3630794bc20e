$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  lerojd workflow configuration. Defaults are set here (the one place they live); unknown keys are errors.
type: object
additionalProperties: false
properties:
  vod_root:
    description: "path to view_of_delft_PUBLIC; sets data.vod_root and data.source: vod (--config vod_root=/path)"
    type: [string, "null"]
    default: null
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
          frames: {type: integer, minimum: 20, default: 400, description: "frames generated"}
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
        description: "[x_min, y_min, x_max, y_max] in dedup.crop_frame kept before de-duplication; null keeps all"
        type: [array, "null"]
        items: {type: number}
        minItems: 4
        maxItems: 4
        default: [0.0, -25.6, 51.2, 25.6]
      crop_frame:
        description: "frame of dedup.crop: radar (the detector's, per-frame calibration) or lidar (the release's crop)"
        type: string
        enum: [radar, lidar]
        default: radar
  thinout:
    type: object
    additionalProperties: false
    default: {}
    properties:
      strategies:
        description: "registered strategies (lerojd.data.thinout.register: random, knn, voxel, and thinout.plugins')"
        type: array
        items: {type: string, pattern: "^[a-z][a-z0-9_]*$"}
        uniqueItems: true
        default: [random, knn, voxel]
      plugins:
        description: "Python files that register more strategies with @lerojd.data.thinout.register"
        type: array
        items: {type: string}
        default: []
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
      config:
        description: "model configuration file of a detector whose per_detector model_config is null (PointPillars)"
        type: string
        default: config/models/pointpillars.yaml
      scale: {enum: [small, paper], default: small, description: "the model configs' scale (every detector's)"}
      anchor_heights:
        description: >
          config: the model config's anchor bottom heights (measured on the mini-VoD); measure: the per-class
          median bottom z of the train split's ground truth, radar frame (lerojd anchor-heights)
        enum: [config, measure]
        default: config
  training:
    type: object
    additionalProperties: false
    default: {}
    properties:
      config:
        description: >
          training hyper-parameters, radar scans and augmentation (fields of lerojd.training.config.TrainConfig) of
          every detector whose per_detector train_config is null
        type: string
        default: config/train/small.yaml
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    default: [0]
  detectors:
    description: >
      detectors the study trains (a path dimension: results/runs/<detector>/...; lerojd.models.registry names
      them); each with its per_detector entry. A config without the key trains PointPillars only;
      config/config.yaml and config/paper.yaml, the default and the paper study, list all three
    type: array
    items: {enum: [pointpillars, dsvt_p, voxel_rcnn]}
    minItems: 1
    uniqueItems: true
    default: [pointpillars]
  per_detector:
    description: >
      per detector: its model, training and KD configuration files (null: the shared model.config,
      training.config, experiments.kd.config) and the experiments it runs: all (every experiment of
      experiments.families) or a list of experiment ids (README, "Experiment ids"), each with the stages it
      needs (a chain's earlier stages, a KD student's teacher); a listed id may come from any family. A
      detector with a list gets its own paper table (DSVT-P: Table 5; Voxel R-CNN: the supplementary's)
    type: object
    additionalProperties: false
    default: {}
    properties:
      pointpillars:
        type: object
        additionalProperties: false
        default: {}
        properties:
          model_config: &model_config
            description: "the detector's model YAML (its `detector:` key must name it); null: model.config"
            type: [string, "null"]
            default: null
          train_config: &train_config
            description: "the detector's training config (config/train/*.yaml); null: training.config"
            type: [string, "null"]
            default: null
          kd_config: &kd_config
            description: "its KD students' config (config/kd/*.yaml: their schedule and LR); null: experiments.kd.config"
            type: [string, "null"]
            default: null
          experiments: &detector_experiments
            description: "all, or a list of experiment ids (with the stages they need)"
            type: [string, array]
            pattern: "^all$"
            items: {type: string, pattern: "^(sstm|mstm|kd)-[A-Za-z0-9_-]+$"}
            minItems: 1
            uniqueItems: true
            default: all
      dsvt_p:
        type: object
        additionalProperties: false
        default: {}
        properties:
          model_config: {<<: *model_config, default: config/models/dsvt_p.yaml}
          train_config: *train_config
          kd_config: *kd_config
          experiments:  # Table 5's rows
            <<: *detector_experiments
            default: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]
      voxel_rcnn:
        type: object
        additionalProperties: false
        default: {}
        properties:
          model_config: {<<: *model_config, default: config/models/voxel_rcnn.yaml}
          train_config: *train_config
          kd_config: *kd_config
          experiments:  # the supplementary Voxel R-CNN table's rows
            <<: *detector_experiments
            default: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]
  experiments:
    description: >
      experiment families of the study (paper Sec. 4); every family runs for every seed, detector and
      thin-out strategy; a training that several families share (e.g. L-f1) runs once
    type: object
    additionalProperties: false
    default: {}
    properties:
      families:
        type: array
        items: {enum: [sstm, mstm, mstm_to_radar, teachers, kd]}
        uniqueItems: true
        default: [sstm, mstm, mstm_to_radar, teachers, kd]
      sstm:
        description: "single-stage trainings: R, and each modality at every strategy and fraction (Fig. 3 SSTM)"
        type: object
        additionalProperties: false
        default: {}
        properties:
          modalities: {type: array, items: {enum: [L, RL]}, uniqueItems: true, default: [L, RL]}
      mstm:
        description: "multi-stage chains 1 -> 1/2 -> ... per modality and strategy, each stage from the previous one"
        type: object
        additionalProperties: false
        default: {}
        properties:
          modalities: {type: array, items: {enum: [L, RL]}, uniqueItems: true, default: [L, RL]}
          continue_schedule:
            description: "false: each stage starts a fresh refine-length schedule (paper); true: the release's hand-over"
            type: boolean
            default: false
      mstm_to_radar:
        description: >
          Table 2: L_1 ... L_1/(D/2) -> RL_1/D -> R and RL_1 ... RL_1/D -> R for every strategy
        type: object
        additionalProperties: false
        default: {}
        properties:
          modalities: {type: array, items: {enum: [L, RL]}, uniqueItems: true, default: [L, RL]}
          denominator: {enum: [2, 4, 8, 16, 32, 64, 128, 256], default: 16, description: "the last lidar fraction 1/D"}
      teachers:
        description: "Table 3: dataset ids; {strategy} expands over thinout.strategies"
        type: object
        additionalProperties: false
        default: {}
        properties:
          datasets:
            type: array
            items: {type: string, pattern: "^((L|RL)-f1|(L|RL)-(\\{strategy\\}|[a-z][a-z0-9_]*)-f(2|4|8|16|32|64|128|256))$"}
            uniqueItems: true
            default: [L-f1, RL-f1, "RL-{strategy}-f4"]
      kd:
        description: >
          Table 4: a radar-only student of each teacher (an SSTM target, trained once) per KD variant, initialised
          with the teacher's weights; experiment id kd-<teacher dataset>-<variant>
        type: object
        additionalProperties: false
        default: {}
        properties:
          teachers:
            description: "teacher dataset ids; {strategy} expands over thinout.strategies (fraction 1 listed once)"
            type: array
            items: {type: string, pattern: "^((L|RL)-f1|(L|RL)-(\\{strategy\\}|[a-z][a-z0-9_]*)-f(2|4|8|16|32|64|128|256))$"}
            uniqueItems: true
            minItems: 1
            default: [L-f1, RL-f1, "RL-{strategy}-f4"]
          variants:
            description: "init: teacher's weights, fine-tuned on radar; logit, feature, label, joint add KD losses"
            type: array
            items: {enum: [init, logit, feature, label, joint]}
            uniqueItems: true
            minItems: 1
            default: [init, logit, feature, label, joint]
          config:
            description: >
              the KD configuration (loss weights, tau, the student's schedule): config/kd/<scale>.yaml, of every
              detector whose per_detector kd_config is null
            type: string
            default: config/kd/small.yaml
  report:
    type: object
    additionalProperties: false
    default: {}
    properties:
      bootstrap_resamples:
        description: "paired bootstrap over test frames (and seeds) for the 95 % CI of differences to a baseline"
        type: integer
        minimum: 10
        default: 100
      bootstrap_seed: {type: integer, minimum: 0, default: 0}
      qualitative_frames:
        description: "two 5-digit test frame ids for the qualitative BEV figure; null: chosen from the test split"
        type: [array, "null"]
        items: {type: string, pattern: "^[0-9]{5}$"}
        minItems: 1
        maxItems: 4
        default: null
      qualitative_strategy:
        description: "thin-out strategy of the RL^MSTM -> R chain shown in the qualitative figure"
        enum: [random, knn, voxel]
        default: voxel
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
