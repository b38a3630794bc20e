# PointPillars for lerojd (lerojd/models/pointpillars/config.py documents every key; unknown keys are errors).
#
# `base` is the paper scale: the View-of-Delft / OpenPCDet PointPillars configuration that the LEROjD
# paper adopted (docs/pointpillars.md, section 4.1) with the paper's hyper-parameter table (0.16 x 0.16
# x 5 m pillars, 32 points per pillar, range x 0..51.2, y +-25.6, z -3..2 m). `scales.<name>` overrides
# base keys; `small` is sized for a 2-core CPU (see its comment).
#
# Anchor bottom heights (m, radar frame). VoD's config copied KITTI's lidar-frame values (Car -1.78,
# Pedestrian and Cyclist -0.6), but lerojd moves every cloud and box into the RADAR frame
# (docs/conventions.md, section 1), where the ground is much nearer: the radar sits behind the bumper,
# about 0.94 m below VoD's lidar. The mini-VoD rig (lerojd/data/synth/sensors.py) mounts the lidar 1.8 m
# and the radar 0.86 m above the ground, so the road is at z = -0.86 in the radar frame (a little lower
# far ahead: the radar is pitched up 0.4 deg) and pavements about 0.15 m higher. The per-class medians of
# the ground-truth bottom z, `lerojd.models.parts.anchors.anchor_bottom_heights_from_boxes` over a 250-frame
# mini-VoD (seed 0), are Car -0.82, Pedestrian -0.71, Cyclist -0.81 m; the values below are those, rounded
# to 0.05 m. `tests/models/test_anchors.py` re-measures them on a freshly generated mini-VoD. On the real
# VoD, measure them the same way over the train split before a paper-scale run (its rig is not known
# here). Matching ignores z (nearest-BEV IoU), so the values only set the z regression reference.
base:
  point_cloud_range: [0.0, -25.6, -3.0, 51.2, 25.6, 2.0]
  pillar_size: [0.16, 0.16, 5.0]
  max_points_per_pillar: 32
  max_pillars_train: 16000
  max_pillars_eval: 40000
  radar_priority: true
  # the release's LidarRadar7PillarVFE inputs (USE_VR False): 7 raw + 3 cluster + 3 centre = 13 channels
  vfe_features: [x, y, z, rcs, v_r_comp, time, intensity]
  vfe_channels: 64
  layer_nums: [3, 5, 5]
  layer_strides: [2, 2, 2]
  num_filters: [64, 128, 256]
  upsample_strides: [1, 2, 4]
  num_upsample_filters: [128, 128, 128]
  bn_eps: 0.001
  bn_momentum: 0.01
  anchors:
    - {name: Car, size: [3.9, 1.6, 1.56], bottom_height: -0.8, matched_threshold: 0.6, unmatched_threshold: 0.45}
    - {name: Pedestrian, size: [0.8, 0.6, 1.73], bottom_height: -0.7, matched_threshold: 0.5,
       unmatched_threshold: 0.35}
    - {name: Cyclist, size: [1.76, 0.6, 1.73], bottom_height: -0.8, matched_threshold: 0.5,
       unmatched_threshold: 0.35}
  anchor_rotations: [0.0, 1.57]
  dir_offset: 0.78539
  dir_limit_offset: 0.0
  num_dir_bins: 2
  cls_prior: 0.01
  focal_alpha: 0.25
  focal_gamma: 2.0
  smooth_l1_beta: 0.1111111111111111
  code_weights: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  cls_weight: 1.0
  loc_weight: 2.0
  dir_weight: 0.2
  score_thresh: 0.1
  nms_pre_max: 4096
  nms_thresh: 0.01
  nms_post_max: 500

scales:
  paper: {}
  # `small`: the embedded default on a 2-core CPU (about 150 trainings per study). 0.4 m pillars (a 128 x 128
  # grid, 64 x 64 head map), a 16-channel PFN and a [16, 32, 64] backbone with one extra conv per block
  # (96 channels to the head): about 0.1 s forward + backward per batch of 4 lidar frames on one thread,
  # against about 4 s at paper scale (benchmarks/model_step.py; figures in the model's report).
  small:
    pillar_size: [0.4, 0.4, 5.0]
    max_points_per_pillar: 16
    max_pillars_train: 8000
    max_pillars_eval: 12000
    vfe_channels: 16
    layer_nums: [1, 1, 1]
    layer_strides: [2, 2, 2]
    num_filters: [16, 32, 64]
    upsample_strides: [1, 2, 4]
    num_upsample_filters: [32, 32, 32]
