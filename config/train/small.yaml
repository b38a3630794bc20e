# Training at small scale (the embedded mini-VoD on a 2-core CPU). Same optimiser, schedule, augmentation
# and data assembly as config/train/paper.yaml; epochs and patience are scaled down so that one SSTM-length
# training on the default mini-VoD takes about a minute (measured figures: benchmarks/train.py and the
# training logs). Every key is a field of lerojd.training.config.TrainConfig; unknown keys are errors.
batch_size: 4
eval_batch_size: 8
max_epochs_first: 16         # paper 125
max_epochs_refine: 4         # paper 30 (about the paper's 30 / 125 ratio)
patience: 4                  # paper-scale choice 25
min_epochs: 10               # paper-scale choice 50
val_from: 0.5                # val from half of a stage's epochs on (epochs 8-16, 2-4, KD 4-8); paper 0: every epoch
select_region: entire
select_kind: 3d
weight_decay: 0.01
beta2: 0.99
grad_clip: 10.0
drop_last: false
cache_frames: true           # the mini-VoD fits in memory; saves re-reading every epoch
num_workers: 0               # 2 cores: loading in the training process is fastest
deterministic: true
ema_decay: 0.995          # weight EMA for val / test (docs/protocol.md, section 4): steadier across seeds; paper 0
precision: auto              # bf16 autocast where the hardware has fast bf16 (AMX / AVX-512 BF16, bf16 CUDA), else fp32
schedule:
  lr: 0.003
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
