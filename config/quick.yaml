# The quick try: the whole study in miniature, every kind of rule (data, thin-out, SSTM, an MSTM chain, a
# teacher and two KD students, the bootstrap, the tables, the figures and the report), in minutes on a 2-core
# CPU. `make quick` runs it in its own working directory, quick/ (results under quick/results/), so it never
# mixes with the default study's results/. The end-to-end tests run this file too (tests/workflow/).
# PointPillars only; one thin-out strategy (voxel) down to 1/4; a shorter schedule (config/train/quick.yaml).
# Its numbers show the study working, not the paper's findings: for those, `make reproduce`.

vod_root: null

data:
  source: synth
  vod_root: null
  synth: {frames: 160, seed: 0}

split:
  method: sequences
  val_fraction: 0.2
  seed: 0

thinout:
  strategies: [voxel]
  plugins: []
  denominators: [1, 2, 4]
  seed: 0
  voxel_size: 1.0

figures:
  frame: null
  thinout_denominators: [1, 2, 4]

model:
  config: config/models/pointpillars.yaml
  scale: small
  anchor_heights: config

training:
  config: config/train/quick.yaml

seeds: [0]

detectors: [pointpillars]
per_detector:
  pointpillars: {model_config: null, train_config: null, kd_config: null, experiments: all}

experiments:
  families: [sstm, mstm, mstm_to_radar, teachers, kd]
  sstm: {modalities: [L, RL]}
  mstm: {modalities: [L, RL], continue_schedule: false}
  mstm_to_radar: {modalities: [L, RL], denominator: 4}   # L_1 -> L_1/2 -> RL_1/4 -> R; RL_1 -> ... -> RL_1/4 -> R
  teachers: {datasets: [L-f1, RL-f1, "RL-{strategy}-f4"]}
  kd:
    teachers: ["RL-{strategy}-f4"]
    variants: [init, feature]
    config: config/kd/quick.yaml

report:
  bootstrap_resamples: 100
  bootstrap_seed: 0
  qualitative_frames: null
  qualitative_strategy: voxel
