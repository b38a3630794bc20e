# Knowledge distillation for the quick try (config/quick.yaml): config/kd/small.yaml with a shorter student
# schedule. Every key is a field of lerojd.kd.config.KDConfig (documented there); unknown keys are errors.
variant: joint                # lerojd train --kd-variant picks the variant per run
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
roi_grid: 7                  # feature-KD: 7 x 7 rotated RoI-align bins per GT box
teacher_bn_eval: true        # the release ran its teacher's BatchNorm in train mode
# The student's schedule. It starts from its teacher's weights, so it is a fine-tuning run: as long as an
# MSTM radar refinement at this scale would be... twice that (the quick schedule halves it).
epochs: 4                    # small 8, paper-scale 125
lr: 0.003                    # peak one-cycle LR, as every training here
