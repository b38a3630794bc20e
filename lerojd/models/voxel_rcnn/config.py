"""Typed Voxel R-CNN configuration (`config/models/voxel_rcnn.yaml`, scales `paper` and `small`).

Defaults are the `paper` scale: OpenPCDet's 3-class KITTI Voxel R-CNN configuration (voxel_rcnn_3classes)
with the LEROjD supplementary table's voxel size, points per voxel and range (docs/voxel_rcnn.md,
section 6, gives every value's source). Loaded through `lerojd.models.registry.load_model_config`;
unknown keys and inconsistent values stop with a `ConfigError` naming the key.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

from lerojd.data.features import FEATURES
from lerojd.errors import ConfigError
from lerojd.models.parts.config_io import (
    DEFAULT_ANCHORS,
    AnchorClass,
    AnchorHeadConfig,
    DetectorConfigIO,
    anchor_class,
    build_config,
    check_class_order,
    grid_size,
    scalar_value,
    tuple_value,
)
from lerojd.ops.shapes import conv_output_shape

LEVEL_STRIDES = {1: 1, 2: 2, 3: 4, 4: 8}  # nominal stride of x_conv1..x_conv4 (OpenPCDet's multi_scale_3d_strides)


@dataclass(frozen=True)
class PoolGroup:
    """One voxel RoI pooling group: a backbone level, its voxel query and its small PointNet."""

    level: int  # backbone level 1..4 (x_conv1..x_conv4); OpenPCDet 3-class: levels 3 and 4
    query_range: tuple[int, int, int]  # neighbourhood half-size (r_z, r_y, r_x) in that level's voxels, e.g. (2, 2, 2)
    radius: float  # m; neighbours' centres within this distance of the grid point, e.g. 0.4
    nsample: int  # neighbours kept per grid point, e.g. 16
    channels: tuple[int, int]  # (c, c_out) of the aggregation MLPs, e.g. (32, 32)


# OpenPCDet voxel_rcnn_3classes ROI_GRID_POOL: x_conv3 and x_conv4, each with a near and a far query
DEFAULT_POOL = (
    PoolGroup(3, (2, 2, 2), 0.4, 16, (32, 32)), PoolGroup(3, (4, 4, 4), 0.8, 16, (32, 32)),
    PoolGroup(4, (2, 2, 2), 0.8, 16, (32, 32)), PoolGroup(4, (4, 4, 4), 1.6, 16, (32, 32)),
)


@dataclass(frozen=True)
class VoxelRCNNConfig(AnchorHeadConfig, DetectorConfigIO):
    """Every hyper-parameter of the Voxel R-CNN detector; defaults are the `paper` scale."""

    DETECTOR: ClassVar[str] = "voxel_rcnn"  # its name in lerojd.models.registry

    # --- voxelisation and mean VFE ---
    point_cloud_range: tuple[float, ...] = (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)  # xmin ymin zmin xmax ymax zmax (m)
    voxel_size: tuple[float, float, float] = (0.036, 0.032, 0.125)  # (dx, dy, dz) m; LEROjD supplementary table
    max_points_per_voxel: int = 32  # points averaged per voxel (first come, radar first); paper table: 32
    max_voxels_train: int = 16000  # non-empty voxels kept per frame in training (OpenPCDet KITTI)
    max_voxels_eval: int = 40000  # the same in evaluation
    radar_priority: bool = True  # radar points fill a voxel before lidar points (paper Sec. 3.2)
    vfe_features: tuple[str, ...] = ("x", "y", "z", "rcs", "v_r_comp", "time", "intensity")  # averaged columns
    # --- 3D sparse backbone (VoxelBackBone8x) ---
    backbone_channels: tuple[int, int, int, int] = (16, 32, 64, 64)  # channels of levels 1..4
    backbone_subm_layers: tuple[int, int, int, int] = (1, 2, 2, 2)  # submanifold blocks per level after its
    #   first conv (level 1: after the input SubM conv; levels 2-4: after the strided conv)
    backbone_out_channels: int = 128  # channels of conv_out, the z-downsampling conv before height compression
    # --- BEV backbone (BaseBEVBackbone) ---
    layer_nums: tuple[int, ...] = (5, 5)  # extra 3x3 convs per block
    layer_strides: tuple[int, ...] = (1, 2)  # stride of each block's first conv
    num_filters: tuple[int, ...] = (64, 128)  # channels of each block
    upsample_strides: tuple[int, ...] = (1, 2)  # transposed-conv stride bringing each block back to one map
    num_upsample_filters: tuple[int, ...] = (128, 128)  # channels of each upsampled map (sum: the BEV features)
    bn_eps: float = 1e-3  # BatchNorm eps of both backbones (OpenPCDet)
    bn_momentum: float = 0.01  # BatchNorm momentum of both backbones (OpenPCDet)
    # --- anchor RPN head (as PointPillars, docs/pointpillars.md, section 2) ---
    anchors: tuple[AnchorClass, ...] = DEFAULT_ANCHORS  # one per class, in label order
    anchor_rotations: tuple[float, ...] = (0.0, 1.57)  # anchor yaws in rad
    dir_offset: float = 0.78539  # direction-bin offset in rad
    dir_limit_offset: float = 0.0  # limit_period offset used when decoding the direction
    num_dir_bins: int = 2  # direction classifier bins
    cls_prior: float = 0.01  # initial foreground probability of the classification bias
    focal_alpha: float = 0.25  # sigmoid focal loss alpha
    focal_gamma: float = 2.0  # sigmoid focal loss gamma
    smooth_l1_beta: float = 1.0 / 9.0  # smooth-L1 transition point (RPN and RoI-head box regression)
    code_weights: tuple[float, ...] = (1.0,) * 7  # RPN box regression weights per component
    cls_weight: float = 1.0  # RPN classification loss weight
    loc_weight: float = 2.0  # RPN box regression loss weight
    dir_weight: float = 0.2  # RPN direction loss weight
    # --- proposals (class-agnostic NMS of the RPN boxes, no score threshold) ---
    proposal_pre_train: int = 9000  # top RPN boxes by score before NMS, training
    proposal_post_train: int = 512  # proposals kept after NMS, training
    proposal_nms_train: float = 0.8  # rotated BEV IoU threshold, training
    proposal_pre_eval: int = 2048  # the same in evaluation
    proposal_post_eval: int = 100
    proposal_nms_eval: float = 0.7
    # --- proposal-target sampling (training) ---
    roi_per_image: int = 128  # RoIs sampled per frame for the RoI head
    fg_ratio: float = 0.5  # at most this share of them foreground
    reg_fg_thresh: float = 0.55  # 3D IoU above which a RoI regresses its GT box (and counts as foreground)
    cls_fg_thresh: float = 0.75  # 3D IoU above which the IoU-guided score target is 1
    cls_bg_thresh: float = 0.25  # below which it is 0 (linear in between)
    cls_bg_thresh_lo: float = 0.1  # background RoIs below this IoU are "easy"
    hard_bg_ratio: float = 0.8  # share of hard background RoIs among the sampled background
    # --- voxel RoI pooling and the refinement head ---
    roi_grid_size: int = 6  # G: G^3 grid points per RoI
    roi_pool: tuple[PoolGroup, ...] = DEFAULT_POOL  # pooling groups (their outputs are concatenated)
    shared_fc: tuple[int, ...] = (256, 256)  # FC layers on the flattened pooled features
    cls_fc: tuple[int, ...] = (256, 256)  # FC layers of the IoU-score branch
    reg_fc: tuple[int, ...] = (256, 256)  # FC layers of the box-residual branch
    dropout: float = 0.3  # dropout between FC layers of a branch
    rcnn_cls_weight: float = 1.0  # weight of the RoI head's score loss (binary cross-entropy)
    rcnn_reg_weight: float = 1.0  # weight of its box-residual loss (smooth-L1)
    rcnn_corner_weight: float = 1.0  # weight of its corner loss
    rcnn_code_weights: tuple[float, ...] = (1.0,) * 7  # its box regression weights per component
    # --- post-processing of the refined boxes ---
    score_thresh: float = 0.3  # keep refined boxes whose score (sigmoid of the IoU branch) is at least this
    nms_pre_max: int = 4096  # top-k before NMS
    nms_thresh: float = 0.1  # class-agnostic rotated BEV IoU threshold
    nms_post_max: int = 500  # detections kept per frame
    feature_columns: tuple[str, ...] = field(default=FEATURES, repr=False)  # the input point layout (fixed)

    # --- derived values ---
    @property
    def grid_size(self) -> tuple[int, int, int]:
        """Voxels along (x, y, z) (the paper's 0.036 m does not divide 51.2 m: the last 8 mm are dropped)."""
        return grid_size(self.point_cloud_range, self.voxel_size)

    @property
    def sparse_shape(self) -> tuple[int, int, int]:
        """(Z, Y, X) of the backbone's input grid: one extra z layer, as OpenPCDet's VoxelBackBone8x."""
        nx, ny, nz = self.grid_size
        return nz + 1, ny, nx

    @property
    def level_shapes(self) -> dict[int, tuple[int, int, int]]:
        """(Z, Y, X) of levels 1..4 and of conv_out (key 5), from the convolutions' geometry."""
        shapes = {1: self.sparse_shape}
        shapes[2] = conv_output_shape(shapes[1], 3, 2, 1)
        shapes[3] = conv_output_shape(shapes[2], 3, 2, 1)
        shapes[4] = conv_output_shape(shapes[3], 3, 2, (0, 1, 1))
        shapes[5] = conv_output_shape(shapes[4], (3, 1, 1), (2, 1, 1), 0)
        return shapes

    @property
    def bev_channels(self) -> int:
        """Channels of the height-compressed map: conv_out channels x its z layers."""
        return self.backbone_out_channels * self.level_shapes[5][0]

    @property
    def feature_map_size(self) -> tuple[int, int]:
        """(H, W) of the BEV map the RPN runs on (level 4's y, x; BEV backbone output at the same size)."""
        _, h, w = self.level_shapes[5]
        return h, w

    @classmethod
    def from_yaml(cls, merged: dict[str, Any], where: str) -> VoxelRCNNConfig:
        return _build(dict(merged), where=where)


_POOL_KEYS = {f.name for f in dataclasses.fields(PoolGroup)}
_FIXED_LENGTH = {"point_cloud_range": 6, "voxel_size": 3, "code_weights": 7, "rcnn_code_weights": 7,
                 "backbone_channels": 4, "backbone_subm_layers": 4}


def _pool_group(d: Any, i: int) -> PoolGroup:
    key = f"roi_pool[{i}]"
    if not isinstance(d, dict) or set(d) != _POOL_KEYS:
        raise ConfigError(f"model config key {key!r}: expected exactly the keys {sorted(_POOL_KEYS)}")
    g = PoolGroup(level=scalar_value(d["level"], int, f"{key}.level"),
                  query_range=tuple_value(d["query_range"], f"{key}.query_range", int, 3),
                  radius=scalar_value(d["radius"], float, f"{key}.radius"),
                  nsample=scalar_value(d["nsample"], int, f"{key}.nsample"),
                  channels=tuple_value(d["channels"], f"{key}.channels", int, 2))
    if g.level not in LEVEL_STRIDES or min(g.query_range) < 0 or g.radius <= 0 or g.nsample < 1 \
            or min(g.channels) < 1:
        raise ConfigError(f"model config key {key!r}: need level 1..4, query_range >= 0, radius > 0, "
                          "nsample >= 1 and positive channels")
    return g


def _build(d: dict[str, Any], where: str) -> VoxelRCNNConfig:
    """Dict of YAML values -> validated config (unknown keys are errors)."""
    cfg = build_config(VoxelRCNNConfig, d, where, structured={"anchors": anchor_class, "roi_pool": _pool_group},
                       fixed_length=_FIXED_LENGTH)
    _validate(cfg, where)
    return cfg


def _validate(cfg: VoxelRCNNConfig, where: str) -> None:
    try:
        check_class_order(cfg.class_names, "anchors")
    except ValueError as err:
        raise ConfigError(f"{where}: {err}") from None
    bad = [f for f in cfg.vfe_features if f not in FEATURES]
    if bad:
        raise ConfigError(f"{where}: 'vfe_features' has unknown column(s) {bad}; known: {list(FEATURES)}")
    r, s = cfg.point_cloud_range, cfg.voxel_size
    for i, axis in enumerate("xyz"):
        if r[i + 3] <= r[i] or s[i] <= 0:
            raise ConfigError(f"{where}: empty range or non-positive voxel_size along {axis}")
    if min(cfg.level_shapes[5]) < 1:
        raise ConfigError(f"{where}: the grid {cfg.sparse_shape} (z, y, x) is too small for the backbone's "
                          f"downsampling (conv_out would be {cfg.level_shapes[5]}); use more z voxels "
                          "(voxel_size[2])")
    n_blocks = len(cfg.layer_nums)
    if n_blocks == 0 or not (len(cfg.layer_strides) == len(cfg.num_filters) == len(cfg.upsample_strides)
                             == len(cfg.num_upsample_filters) == n_blocks):
        raise ConfigError(f"{where}: layer_nums, layer_strides, num_filters, upsample_strides and "
                          "num_upsample_filters must have the same non-zero length")
    stride = 1
    h, w = cfg.feature_map_size
    for i, (st, up) in enumerate(zip(cfg.layer_strides, cfg.upsample_strides, strict=True)):
        stride *= st
        if h % stride or w % stride or stride != up:
            raise ConfigError(f"{where}: BEV block {i}: the map {h}x{w} must be divisible by its stride {stride}, "
                              "and upsample_strides must bring every block back to it")
    if min(cfg.backbone_channels) < 1 or min(cfg.backbone_subm_layers) < 0 or cfg.backbone_out_channels < 1:
        raise ConfigError(f"{where}: backbone channels must be positive and backbone_subm_layers >= 0")
    if min(cfg.max_points_per_voxel, cfg.max_voxels_train, cfg.max_voxels_eval, cfg.num_dir_bins) < 1:
        raise ConfigError(f"{where}: max points/voxels and num_dir_bins must be positive")
    if not cfg.anchor_rotations:
        raise ConfigError(f"{where}: anchor_rotations must be non-empty")
    if min(cfg.proposal_pre_train, cfg.proposal_post_train, cfg.proposal_pre_eval, cfg.proposal_post_eval,
           cfg.roi_per_image, cfg.roi_grid_size) < 1:
        raise ConfigError(f"{where}: proposal counts, roi_per_image and roi_grid_size must be positive")
    if not (0.0 <= cfg.cls_bg_thresh_lo <= cfg.cls_bg_thresh < cfg.cls_fg_thresh <= 1.0
            and 0.0 < cfg.reg_fg_thresh <= 1.0 and 0.0 < cfg.fg_ratio <= 1.0 and 0.0 <= cfg.hard_bg_ratio <= 1.0):
        raise ConfigError(f"{where}: need 0 <= cls_bg_thresh_lo <= cls_bg_thresh < cls_fg_thresh <= 1, "
                          "reg_fg_thresh and fg_ratio in (0, 1], hard_bg_ratio in [0, 1]")
    if not 0.0 <= cfg.dropout < 1.0:
        raise ConfigError(f"{where}: 'dropout' must be in [0, 1)")
