# The embedded default: a generated mini-VoD at small scale, for a 2-core CPU (make reproduce).
# Every key is documented in workflow/schemas/config.schema.yaml; config/paper.yaml is the paper-scale run.

data:
  source: synth          # synth: generate the mini-VoD; vod: link the real dataset at data.vod_root
  vod_root: null
  synth: {frames: 320, seed: 0}

split:
  method: sequences      # whole sequences, 80 / 20 (paper Sec. 4.1); the official val is our test split
  val_fraction: 0.2
  seed: 0

dedup:
  crop: [0.0, -25.6, 52.2, 25.6]   # lidar frame x_min y_min x_max y_max, the release's radar view

thinout:
  strategies: [random, knn, voxel]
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

training:
  config: config/train/small.yaml

seeds: [0]

# Single-stage trainings (SSTM) to run; dataset ids: R, L-f1, RL-f1, L-<strategy>-f<D>, RL-<strategy>-f<D>.
sstm: [L-f1, RL-f1, R]

evaluation:
  recall_points: 11
  regions:
    entire: {}
    corridor: {x: [-4.0, 4.0], z: [null, 25.0], closed: true}
    sr: {z: [0.0, 30.0]}
    mr: {z: [30.0, 50.0]}
