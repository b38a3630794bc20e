# Voxel R-CNN for lerojd (lerojd/models/voxel_rcnn/config.py documents every key; unknown keys are errors).
#
# `base` is the paper scale: OpenPCDet's 3-class KITTI Voxel R-CNN (voxel_rcnn_3classes: MeanVFE,
# VoxelBackBone8x, HeightCompression to 256 channels, BaseBEVBackbone [5, 5], AnchorHeadSingle, VoxelRCNNHead
# pooling x_conv3 and x_conv4), "the standard setup utilized on the KITTI dataset in OpenPCDet" of the LEROjD
# supplementary, with its table "Parameters used for Voxel R-CNN": voxel 0.036 x 0.032 x 0.125 m, 32 points
# per voxel, range x 0..51.2, y +-25.6, z -3..2 m (learning rate 0.01: a train-config key, see
# docs/voxel_rcnn.md, section 6). Anchors as config/models/pointpillars.yaml: KITTI's sizes and IoU thresholds
# with radar-frame bottom heights (that file's header gives the measurement). docs/voxel_rcnn.md, section 6,
# lists every value with its source; section 7 the small scale and its measured step cost.
detector: voxel_rcnn
base:
  point_cloud_range: [0.0, -25.6, -3.0, 51.2, 25.6, 2.0]
  voxel_size: [0.036, 0.032, 0.125]
  max_points_per_voxel: 32
  max_voxels_train: 16000
  max_voxels_eval: 40000
  radar_priority: true
  vfe_features: [x, y, z, rcs, v_r_comp, time, intensity]
  backbone_channels: [16, 32, 64, 64]
  backbone_subm_layers: [1, 2, 2, 2]
  backbone_out_channels: 128
  layer_nums: [5, 5]
  layer_strides: [1, 2]
  num_filters: [64, 128]
  upsample_strides: [1, 2]
  num_upsample_filters: [128, 128]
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
  proposal_pre_train: 9000
  proposal_post_train: 512
  proposal_nms_train: 0.8
  proposal_pre_eval: 2048
  proposal_post_eval: 100
  proposal_nms_eval: 0.7
  roi_per_image: 128
  fg_ratio: 0.5
  reg_fg_thresh: 0.55
  cls_fg_thresh: 0.75
  cls_bg_thresh: 0.25
  cls_bg_thresh_lo: 0.1
  hard_bg_ratio: 0.8
  roi_grid_size: 6
  roi_pool:
    - {level: 3, query_range: [2, 2, 2], radius: 0.4, nsample: 16, channels: [32, 32]}
    - {level: 3, query_range: [4, 4, 4], radius: 0.8, nsample: 16, channels: [32, 32]}
    - {level: 4, query_range: [2, 2, 2], radius: 0.8, nsample: 16, channels: [32, 32]}
    - {level: 4, query_range: [4, 4, 4], radius: 1.6, nsample: 16, channels: [32, 32]}
  shared_fc: [256, 256]
  cls_fc: [256, 256]
  reg_fc: [256, 256]
  dropout: 0.3
  rcnn_cls_weight: 1.0
  rcnn_reg_weight: 1.0
  rcnn_corner_weight: 1.0
  rcnn_code_weights: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  score_thresh: 0.3
  nms_pre_max: 4096
  nms_thresh: 0.1
  nms_post_max: 500

scales:
  paper: {}
  # `small`: the embedded default on a 2-core CPU (docs/voxel_rcnn.md, section 7, with the measured cost).
  small:
    # 0.1 m voxels in x / y: a 64 x 64 BEV at stride 8 (0.8 m cells, as PointPillars `small`); 0.2 m cells of
    # 1.6 m found almost no radar pedestrians or cyclists (docs/voxel_rcnn.md, section 7, with the measurement)
    voxel_size: [0.1, 0.1, 0.2]
    max_points_per_voxel: 16
    max_voxels_train: 8000
    max_voxels_eval: 12000
    backbone_channels: [8, 16, 32, 32]
    backbone_subm_layers: [0, 1, 1, 1]
    backbone_out_channels: 32
    layer_nums: [1, 1]
    num_filters: [32, 64]
    num_upsample_filters: [32, 32]
    proposal_pre_train: 128
    proposal_post_train: 64
    proposal_pre_eval: 256
    proposal_post_eval: 50
    roi_per_image: 32
    roi_grid_size: 3
    roi_pool:
      - {level: 3, query_range: [1, 1, 1], radius: 0.8, nsample: 8, channels: [16, 16]}
      - {level: 4, query_range: [1, 1, 1], radius: 1.6, nsample: 8, channels: [16, 16]}
    shared_fc: [128, 128]
    cls_fc: [128, 128]
    reg_fc: [128, 128]
    # The IoU branch scores radar VRUs low at this size: 0.3 (OpenPCDet's KITTI value, kept at paper scale)
    # dropped most of them (docs/voxel_rcnn.md, section 7, with the measurement).
    score_thresh: 0.1
