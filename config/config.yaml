# The embedded default: a generated mini-VoD at small scale, for a 2-core CPU (make reproduce). The study reads
# it when no --configfile is given; a --configfile replaces it (keys it leaves out take the schema's defaults,
# environment.md, "The configuration"). Every key is documented in
# workflow/schemas/config.schema.yaml; config/paper.yaml is the paper-scale run.

vod_root: null           # a real VoD root; sets data.vod_root and data.source: vod (--config vod_root=/path)

data:
  source: synth          # synth: generate the mini-VoD; vod: link the real dataset at data.vod_root
  vod_root: null
  synth: {frames: 400, seed: 0}

split:
  method: sequences      # whole sequences drawn into val towards val_fraction (paper Sec. 4.1: 80 / 20; the
                         # default mini-VoD gets 23.4 %, two sequences: docs/vod.md, section 7); official val = test
  val_fraction: 0.2
  seed: 0

dedup:
  crop: [0.0, -25.6, 51.2, 25.6]   # x_min y_min x_max y_max in crop_frame: the detection range
  crop_frame: radar                # radar, or lidar with [0.0, -25.6, 52.2, 25.6] for the release's crop

thinout:
  strategies: [random, knn, voxel]   # registered in lerojd/data/thinout.py (or by a plugins file)
  plugins: []                        # Python files that register more strategies (docs/conventions.md)
  denominators: [1, 2, 4, 8, 16, 32, 64, 128, 256]
  seed: 0
  voxel_size: 1.0
  knn_radar_scans: 5
  knn_empty_radar: random

figures:
  frame: null           # frame shown by the example figures; null: the first test frame
  thinout_denominators: [1, 4, 16, 64, 256]

model:
  config: config/models/pointpillars.yaml
  scale: small
  anchor_heights: config   # the model config's values (measured on the mini-VoD); measure: from the train GT

training:
  config: config/train/small.yaml

seeds: [0]

# The study's trainings, path dimension results/runs/<detector>/<experiment>/seed<N>/ (README, "Experiment ids").
# PointPillars runs every family; DSVT-P and Voxel R-CNN the rows of Table 5 and the supplementary Voxel R-CNN
# table (with their teachers and chains: 10 trainings each). null: the shared model.config, training.config
# (small.yaml: the same small-scale protocol for every detector) and experiments.kd.config.
detectors: [pointpillars, dsvt_p, voxel_rcnn]
per_detector:
  pointpillars: {model_config: null, train_config: null, kd_config: null, experiments: all}
  dsvt_p:
    model_config: config/models/dsvt_p.yaml
    train_config: null
    kd_config: null
    experiments: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]
  voxel_rcnn:
    model_config: config/models/voxel_rcnn.yaml
    train_config: null
    kd_config: null
    experiments: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]

experiments:
  families: [sstm, mstm, mstm_to_radar, teachers, kd]   # Fig. 3 SSTM, Fig. 3 MSTM, Table 2, Tables 3, 4
  sstm: {modalities: [L, RL]}                        # plus R^SSTM; every strategy x thinout.denominators
  mstm: {modalities: [L, RL], continue_schedule: false}   # chains 1 -> 1/2 -> ... -> the last denominator
  mstm_to_radar: {modalities: [L, RL], denominator: 16}   # L_1..L_1/8 -> RL_1/16 -> R; RL_1..RL_1/16 -> R
  teachers: {datasets: [L-f1, RL-f1, "RL-{strategy}-f4"]}
  kd:                                                # Table 4: a radar student per teacher x variant
    teachers: [L-f1, RL-f1, "RL-{strategy}-f4"]     # fraction-1 teachers once: 5 teachers, 25 students
    variants: [init, logit, feature, label, joint]
    config: config/kd/small.yaml

report:
  bootstrap_resamples: 100   # paired bootstrap over test frames (and seeds) for the CIs of differences
  bootstrap_seed: 0
  qualitative_frames: null   # null: the busiest test frame of each half of the test list
  qualitative_strategy: voxel

evaluation:
  recall_points: 11
  regions:
    entire: {}
    corridor: {x: [-4.0, 4.0], z: [null, 25.0], closed: true}
    sr: {z: [0.0, 30.0]}
    mr: {z: [30.0, 50.0]}
