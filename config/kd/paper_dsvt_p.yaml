# Knowledge distillation of DSVT-P students at paper scale: config/kd/paper.yaml with the
# student's learning rate 0.0003, DSVT-P's (docs/dsvt.md, section 4.3; config/train/paper_dsvt_p.yaml).
# Every key is a field of lerojd.kd.config.KDConfig (documented there); unknown keys are errors.
variant: joint
weights:                     # the paper's supplementary table "Weighting of knowledge distillation losses"
  reg: 1.0
  cls: 1.0
  feat: 0.1
  l_reg: 0.3
  l_cls: 0.001
tau: [0.6, 0.5, 0.5]         # label-KD score thresholds Car, Pedestrian, Cyclist (the release)
label_duplicate_iou: 0.1     # a teacher box overlapping a GT box by more is that object: dropped
logit_reg_anchors: teacher_confident   # logit-KD regression's anchors; student_positive: the release's
logit_score_thresh: 0.5      # teacher_confident: the anchors the teacher scores >= 0.5
roi_grid: 7                  # feature-KD: 7 x 7 rotated RoI-align bins per GT box (SparseKD)
teacher_bn_eval: true        # the release ran its teacher's BatchNorm in train mode
# The student's schedule: the paper trains every SSTM for at most 125 epochs with early stopping; the
# release's student config kept that 125-epoch schedule (but broke off its KD loop at epoch 100).
epochs: 125
lr: 0.0003                   # DSVT-P's paper learning rate (its training config)
