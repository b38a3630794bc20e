# Training for the quick try (config/quick.yaml): config/train/small.yaml with fewer epochs, so that the
# whole quick study runs in minutes on a 2-core CPU. Every key is a field of lerojd.training.config.TrainConfig.
batch_size: 2                # small 4: twice the steps in the few epochs (batch 4 scored 0 mAP after 8)
eval_batch_size: 8
max_epochs_first: 8          # small 16, paper 125
max_epochs_refine: 2         # small 4, paper 30
patience: 2
min_epochs: 6
val_from: 0.5
select_region: entire
select_kind: 3d
weight_decay: 0.01
beta2: 0.99
grad_clip: 10.0
drop_last: false
cache_frames: true
num_workers: 0
deterministic: true
ema_decay: 0.99              # small 0.995: fewer steps to average over
precision: auto
schedule:
  lr: 0.006                  # small 0.003: measured 29.8 against 17.6 SR mAP for R after 8 epochs
  div_factor: 10.0
  pct_start: 0.25
  final_div: 10000.0
  moms: [0.95, 0.85]
  cube_root: true
augment:
  flip_prob: 0.5
  scale_min: 0.95
  scale_max: 1.05
  shuffle_points: true
data:
  radar_scans: 5
  fov_only: true
