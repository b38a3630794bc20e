# Paper scale on the real View-of-Delft dataset (GPU or SLURM). Run with
#   snakemake --configfile config/paper.yaml --config data.vod_root=/path/to/view_of_delft_PUBLIC --cores all
# or on SLURM with --workflow-profile workflow/profiles/slurm (see environment.md).

data:
  source: vod
  vod_root: null          # set on the command line or here: the folder holding lidar/, radar/, radar_5frames/

split:
  # The paper's own split: the release's ImageSets as frame-id ranges (reference notes, section 7).
  method: ranges
  ranges:
    train: [[544, 1311], [1803, 2531], [3610, 4047], [4049, 4386], [6759, 7542], [8481, 9095], [9518, 9930]]
    val: [[1312, 1802], [3277, 3574], [4387, 4651]]

dedup:
  crop: [0.0, -25.6, 52.2, 25.6]

thinout:
  strategies: [random, knn, voxel]
  denominators: [1, 2, 4, 8, 16, 32, 64, 128, 256]
  seed: 0
  voxel_size: 1.0
  knn_radar_scans: 5
  knn_empty_radar: random

model:
  config: config/models/pointpillars.yaml
  scale: paper

training:
  config: config/train/paper.yaml

seeds: [0, 1, 2]

sstm: [L-f1, RL-f1, R]
