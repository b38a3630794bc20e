# DSVT-P for lerojd (lerojd/models/dsvt/config.py documents every key; unknown keys are errors).
#
# `base` is the paper scale: the LEROjD supplementary table "Parameters used for DSVT-P" (voxel 0.2031 x 0.2031
# x 5 m, range x 0..51.2, y +-25.6, z -3..2 m, sparse shape 252 x 252 x 1, window 12 x 12 x 1, hybrid factor
# 2 x 2 x 1, shifts [[0, 0, 0], [6, 6, 0]] (the table's "Input dimension"), 4 layers, NMS 0.01) on top of the
# release's tools/cfgs/VoD_student/DSVT.yaml (OpenPCDet's Waymo dsvt_pillar.yaml with VoD classes,
# class-agnostic NMS 0.01). docs/dsvt.md, section 4, gives every value's source. The learning rate 0.0003
# belongs to the training config (docs/dsvt.md, section 4.3).
#
# Pillar size: the table's 0.2031 m is 51.2 / 252 rounded; the exact quotient is used so that the 252 x 252
# grid covers the range exactly (0.2031 would leave a 2 cm strip at the far x and y edges outside the grid).
detector: dsvt_p
base:
  point_cloud_range: [0.0, -25.6, -3.0, 51.2, 25.6, 2.0]
  pillar_size: [0.20317460317460317, 0.20317460317460317, 5.0]
  class_names: [Car, Pedestrian, Cyclist]
  vfe_features: [x, y, z, rcs, v_r_comp, time, intensity]
  # the table's "Max #points/pillar 32" has no effect in the release: its DynamicVoxelVFE reads no cap (0: none)
  max_points_per_pillar: 0
  vfe_filters: [192, 192]
  bn_eps: 0.001
  bn_momentum: 0.01
  d_model: 192
  set_size: [36]
  num_blocks: [4]
  num_heads: [8]
  dim_feedforward: [384]
  window_shape: [[12, 12, 1]]
  hybrid_factor: [2, 2, 1]
  shifts: [[[0, 0, 0], [6, 6, 0]]]
  downsample_stride: []
  dropout: 0.0
  activation: gelu
  normalize_pos: false
  layer_nums: [1, 2, 2]
  layer_strides: [1, 2, 2]
  num_filters: [128, 128, 256]
  upsample_strides: [1, 2, 4]
  num_upsample_filters: [128, 128, 128]
  shared_conv_channel: 64
  num_hm_conv: 2
  head_num_conv: 2
  hm_init_bias: -2.19
  iou_head: true
  num_max_objs: 500
  gaussian_overlap: 0.1
  min_radius: 2
  cls_weight: 1.0
  loc_weight: 2.0
  code_weights: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  iou_reg_loss: true
  score_thresh: 0.1
  post_center_limit_range: [-80.0, -80.0, -10.0, 80.0, 80.0, 10.0]
  max_obj_per_sample: 500
  use_iou_to_rectify_score: true
  iou_rectifier: [0.68, 0.71, 0.65]
  nms_thresh: 0.01
  nms_pre_max: 4096
  nms_post_max: 500

scales:
  paper: {}
  # `small`: the embedded default on a 2-core CPU (docs/dsvt.md, section 4.2 gives the measured step cost).
  # 0.4 m pillars (128 x 128 grid) with at most 16 points each (radar first, as PointPillars `small`), a
  # [16, 32] VFE, 32-wide tokens with 2 heads, two DSVT blocks (one per partition, so both the plain and the
  # shifted hybrid windows are used), the BEV backbone at stride 2 (a 64 x 64 head map, as PointPillars
  # `small`) with [16, 32, 64] filters, and a CenterHead of 16 channels whose separate heads are one conv each.
  small:
    pillar_size: [0.4, 0.4, 5.0]
    max_points_per_pillar: 16
    vfe_filters: [16, 32]
    d_model: 32
    num_blocks: [2]
    num_heads: [2]
    dim_feedforward: [64]
    layer_nums: [0, 1, 1]
    layer_strides: [2, 2, 2]
    num_filters: [16, 32, 64]
    upsample_strides: [1, 2, 4]
    num_upsample_filters: [32, 32, 32]
    shared_conv_channel: 16
    num_hm_conv: 1
    head_num_conv: 1
