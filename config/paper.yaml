# Paper scale on the real View-of-Delft dataset (GPU or SLURM). Run with
#   snakemake --cores all --configfile config/paper.yaml --config vod_root=/path/to/view_of_delft_PUBLIC
# or on SLURM with --workflow-profile workflow/profiles/slurm (see environment.md).

data:
  source: vod
  vod_root: null          # set here, or on the command line as the top-level `vod_root` (the folder holding
                          # lidar/, radar/, radar_5frames/); Snakemake refuses dotted --config keys

split:
  # The paper's own split: the release's ImageSets as frame-id ranges (docs/vod.md, section 7).
  method: ranges
  ranges:
    train: [[544, 1311], [1803, 2531], [3610, 4047], [4049, 4386], [6759, 7542], [8481, 9095], [9518, 9930]]
    val: [[1312, 1802], [3277, 3574], [4387, 4651]]

dedup:
  crop: [0.0, -25.6, 51.2, 25.6]
  crop_frame: radar

thinout:
  strategies: [random, knn, voxel]
  plugins: []
  denominators: [1, 2, 4, 8, 16, 32, 64, 128, 256]
  seed: 0
  voxel_size: 1.0
  knn_radar_scans: 5
  knn_empty_radar: random

model:
  config: config/models/pointpillars.yaml
  scale: paper
  anchor_heights: measure  # VoD's rig is not the mini-VoD's: measure the anchor heights on the train split

training:
  config: config/train/paper.yaml

seeds: [0, 1, 2]

# The whole PointPillars study (paper Sec. 4): 133 trainings per seed; DSVT-P (Table 5) and Voxel R-CNN (the
# supplementary table) 10 each, with their paper learning rates (0.0003, 0.01) for training and KD students.
detectors: [pointpillars, dsvt_p, voxel_rcnn]
per_detector:
  pointpillars: {model_config: null, train_config: null, kd_config: null, experiments: all}
  dsvt_p:
    model_config: config/models/dsvt_p.yaml
    train_config: config/train/paper_dsvt_p.yaml
    kd_config: config/kd/paper_dsvt_p.yaml
    experiments: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]
  voxel_rcnn:
    model_config: config/models/voxel_rcnn.yaml
    train_config: config/train/paper_voxel_rcnn.yaml
    kd_config: config/kd/paper_voxel_rcnn.yaml
    experiments: [sstm-R, mstm-RL-voxel-f16-R, kd-RL-voxel-f4-init, kd-RL-voxel-f4-feature]

experiments:
  families: [sstm, mstm, mstm_to_radar, teachers, kd]
  sstm: {modalities: [L, RL]}
  mstm: {modalities: [L, RL], continue_schedule: false}
  mstm_to_radar: {modalities: [L, RL], denominator: 16}
  teachers: {datasets: [L-f1, RL-f1, "RL-{strategy}-f4"]}
  kd:                                                # Table 4: a radar student per teacher x variant
    teachers: [L-f1, RL-f1, "RL-{strategy}-f4"]     # fraction-1 teachers once: 5 teachers, 25 students
    variants: [init, logit, feature, label, joint]
    config: config/kd/paper.yaml

report:
  bootstrap_resamples: 1000
