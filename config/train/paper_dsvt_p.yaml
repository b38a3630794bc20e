# Training DSVT-P at paper scale (VoD, GPU): config/train/paper.yaml with DSVT-P's learning rate
# from the LEROjD supplementary, 0.0003 (docs/dsvt.md, section 4.3); everything else is the study's one
# protocol (docs/protocol.md, section 4); tests/workflow/test_dag.py checks that the two differ in
# schedule.lr only. Every key is a field of lerojd.training.config.TrainConfig; unknown keys are errors.
batch_size: 8                # release: BATCH_SIZE_PER_GPU 8
eval_batch_size: 8
max_epochs_first: 125        # paper: SSTM and the first MSTM stage, early stopping within 125 epochs
max_epochs_refine: 30        # paper: each MSTM refinement stage, 30 epochs
# Early stopping (the paper names no values; our choice): stop after `patience` epochs without a better
# val mAP, but not before `min_epochs` (past the 31-epoch warm-up). A refinement stage (30 epochs) thus
# runs all its epochs and keeps its best one, as the paper's "each refinement step is trained for 30 epochs".
patience: 25
min_epochs: 50
select_region: entire        # selection metric: val mAP over the entire annotated area ...
select_kind: 3d              # ... 3D, at the VoD IoU set (0.5 / 0.25 / 0.25), AP11
weight_decay: 0.01
beta2: 0.99
grad_clip: 10.0
drop_last: false
cache_frames: false          # VoD lidar is too large to keep in memory
num_workers: 4
deterministic: true
ema_decay: 0.0               # no weight EMA: the paper evaluates the trained weights (lerojd/training/ema.py)
precision: auto              # bf16 autocast where the hardware has fast bf16 (AMX / AVX-512 BF16, bf16 CUDA), else fp32
schedule:
  lr: 0.0003                     # DSVT-P (paper.yaml: 0.003)
  div_factor: 10.0
  pct_start: 0.25
  final_div: 10000.0
  moms: [0.95, 0.85]
  cube_root: true            # the release's cos(pi * cbrt(pct)) annealing
augment:
  flip_prob: 0.5
  scale_min: 0.95
  scale_max: 1.05
  shuffle_points: true
data:
  radar_scans: 5             # radar_5frames (paper Sec. 4.1)
  fov_only: true             # FOV_POINTS_ONLY, as the release
