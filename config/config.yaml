# The embedded default: a generated mini-VoD at small scale, for a 2-core CPU (make reproduce).
# Every key is documented in workflow/schemas/config.schema.yaml; config/paper.yaml is the paper-scale run.

vod_root: null           # a real VoD root (sets data.vod_root): --config vod_root=/path/to/view_of_delft_PUBLIC

data:
  source: synth          # synth: generate the mini-VoD; vod: link the real dataset at data.vod_root
  vod_root: null
  synth: {frames: 320, seed: 0}

split:
  method: sequences      # whole sequences drawn into val towards val_fraction (paper Sec. 4.1: 80 / 20; the
                         # default mini-VoD gets 14.5 %, one sequence: docs/vod.md, section 7); official val = test
  val_fraction: 0.2
  seed: 0

dedup:
  crop: [0.0, -25.6, 51.2, 25.6]   # x_min y_min x_max y_max in crop_frame: the detection range
  crop_frame: radar                # radar, or lidar with [0.0, -25.6, 52.2, 25.6] for the release's crop

thinout:
  strategies: [random, knn, voxel]   # registered in lerojd/thinout.py (or by a plugins file)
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
detectors: [pointpillars]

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
