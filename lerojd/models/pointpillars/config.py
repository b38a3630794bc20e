"""Typed PointPillars configuration and its loader (`config/models/pointpillars.yaml`, two scales).

Loaded through `lerojd.models.registry.load_model_config`. The YAML holds a `base` block (the paper
scale: the VoD / OpenPCDet PointPillars configuration,
docs/pointpillars.md, section 4.1, and the LEROjD paper's Table "Parameters used for
PointPillars") and a `scales` block whose entries override base keys (`paper: {}`, `small: {...}`).
Unknown keys, unknown scales and inconsistent values stop with a `ConfigError` naming the key.
"""

from __future__ import annotations

import math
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
)


@dataclass(frozen=True)
class ModelConfig(AnchorHeadConfig, DetectorConfigIO):
    """Every hyper-parameter of the PointPillars detector; defaults are the `paper` scale."""

    DETECTOR: ClassVar[str] = "pointpillars"  # its name in lerojd.models.registry

    # --- pillarisation (docs/pointpillars.md, sections 1.1 and 4.1) ---
    point_cloud_range: tuple[float, ...] = (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)  # xmin ymin zmin xmax ymax zmax (m)
    pillar_size: tuple[float, float, float] = (0.16, 0.16, 5.0)  # pillar (dx, dy, dz) in m; dz spans the z range
    max_points_per_pillar: int = 32  # points kept per pillar (paper table: 32; the release's radar student: 10)
    max_pillars_train: int = 16000  # non-empty pillars kept per frame in training (first come, first kept)
    max_pillars_eval: int = 40000  # the same in evaluation
    radar_priority: bool = True  # radar points fill a pillar before lidar points (paper Sec. 3.2, Nobis et al.)
    # --- pillar feature net ---
    vfe_features: tuple[str, ...] = ("x", "y", "z", "rcs", "v_r_comp", "time", "intensity")  # raw columns fed
    vfe_channels: int = 64  # width of the one PFN layer = channels of the BEV canvas
    # --- BEV backbone (BaseBEVBackbone) ---
    layer_nums: tuple[int, ...] = (3, 5, 5)  # extra 3x3 convs per block after its strided conv
    layer_strides: tuple[int, ...] = (2, 2, 2)  # stride of each block's first conv
    num_filters: tuple[int, ...] = (64, 128, 256)  # channels of each block
    upsample_strides: tuple[int, ...] = (1, 2, 4)  # transposed-conv stride bringing each block to one map
    num_upsample_filters: tuple[int, ...] = (128, 128, 128)  # channels of each upsampled map (sum: 384)
    bn_eps: float = 1e-3  # BatchNorm eps everywhere (OpenPCDet)
    bn_momentum: float = 0.01  # BatchNorm momentum everywhere (OpenPCDet)
    # --- anchor head ---
    anchors: tuple[AnchorClass, ...] = DEFAULT_ANCHORS  # one per class, in label order (class id 0, 1, 2)
    anchor_rotations: tuple[float, ...] = (0.0, 1.57)  # anchor yaws in rad (OpenPCDet: 0 and 1.57)
    dir_offset: float = 0.78539  # direction-bin offset in rad
    dir_limit_offset: float = 0.0  # limit_period offset used when decoding the direction
    num_dir_bins: int = 2  # direction classifier bins
    cls_prior: float = 0.01  # initial foreground probability of the classification bias
    # --- losses ---
    focal_alpha: float = 0.25  # sigmoid focal loss alpha
    focal_gamma: float = 2.0  # sigmoid focal loss gamma
    smooth_l1_beta: float = 1.0 / 9.0  # smooth-L1 transition point (second.pytorch sigma 3)
    code_weights: tuple[float, ...] = (1.0,) * 7  # per-component weights of the box regression loss
    cls_weight: float = 1.0  # weight of the classification loss
    loc_weight: float = 2.0  # weight of the box regression loss
    dir_weight: float = 0.2  # weight of the direction loss
    # --- post-processing (docs/pointpillars.md, section 3.2) ---
    score_thresh: float = 0.1  # keep anchors whose max class probability is at least this
    nms_pre_max: int = 4096  # top-k candidates before NMS
    nms_thresh: float = 0.01  # class-agnostic rotated BEV IoU above which a box is suppressed
    nms_post_max: int = 500  # detections kept per frame after NMS
    feature_columns: tuple[str, ...] = field(default=FEATURES, repr=False)  # the input point layout (fixed)

    # --- derived values ---
    @property
    def grid_size(self) -> tuple[int, int, int]:
        """Pillars along (x, y, z)."""
        return grid_size(self.point_cloud_range, self.pillar_size)

    @property
    def feature_stride(self) -> int:
        """Stride of the head's feature map relative to the pillar grid."""
        return self.layer_strides[0] // self.upsample_strides[0]

    @property
    def feature_map_size(self) -> tuple[int, int]:
        """(H, W) of the BEV feature map the head runs on: rows along y, columns along x."""
        nx, ny, _ = self.grid_size
        return ny // self.feature_stride, nx // self.feature_stride

    @classmethod
    def from_yaml(cls, merged: dict[str, Any], where: str) -> ModelConfig:
        return _build(dict(merged), where=where)


def _build(d: dict[str, Any], where: str) -> ModelConfig:
    """Dict of YAML values -> validated ModelConfig (unknown keys are errors)."""
    cfg = build_config(ModelConfig, d, where, structured={"anchors": anchor_class},
                       fixed_length={"point_cloud_range": 6, "pillar_size": 3, "code_weights": 7})
    _validate(cfg, where)
    return cfg


def _validate(cfg: ModelConfig, where: str) -> None:
    if not cfg.anchors:
        raise ConfigError(f"{where}: 'anchors' is required")
    try:
        check_class_order(cfg.class_names, "anchors")
    except ValueError as err:
        raise ConfigError(f"{where}: {err}") from None
    bad = [f for f in cfg.vfe_features if f not in FEATURES]
    if bad:
        raise ConfigError(f"{where}: 'vfe_features' has unknown column(s) {bad}; known: {list(FEATURES)}")
    r, s = cfg.point_cloud_range, cfg.pillar_size
    for i, axis in enumerate("xyz"):
        if r[i + 3] <= r[i] or s[i] <= 0:
            raise ConfigError(f"{where}: empty range or non-positive pillar size along {axis}")
        n = (r[i + 3] - r[i]) / s[i]
        if abs(n - round(n)) > 1e-4:
            raise ConfigError(f"{where}: pillar_size {s[i]} does not divide the {axis} range {r[i]}..{r[i + 3]}")
    if cfg.grid_size[2] != 1:
        raise ConfigError(f"{where}: a pillar spans the whole z range: pillar_size[2] must equal zmax - zmin")
    n_blocks = len(cfg.layer_nums)
    if not (len(cfg.layer_strides) == len(cfg.num_filters) == len(cfg.upsample_strides)
            == len(cfg.num_upsample_filters) == n_blocks) or n_blocks == 0:
        raise ConfigError(f"{where}: layer_nums, layer_strides, num_filters, upsample_strides and "
                          "num_upsample_filters must have the same non-zero length")
    strides = [math.prod(cfg.layer_strides[: i + 1]) for i in range(n_blocks)]
    out = {st / up for st, up in zip(strides, cfg.upsample_strides, strict=True)}
    if len(out) != 1 or cfg.layer_strides[0] % cfg.upsample_strides[0]:
        raise ConfigError(f"{where}: every upsampled block must reach the same stride (got {sorted(out)})")
    nx, ny, _ = cfg.grid_size
    if nx % strides[-1] or ny % strides[-1]:
        raise ConfigError(f"{where}: the grid {nx}x{ny} must be divisible by the total stride {strides[-1]}")
    if min(cfg.max_points_per_pillar, cfg.max_pillars_train, cfg.max_pillars_eval, cfg.num_dir_bins) < 1:
        raise ConfigError(f"{where}: max points/pillars and num_dir_bins must be positive")
    if cfg.vfe_channels < 1 or not cfg.anchor_rotations:
        raise ConfigError(f"{where}: vfe_channels must be positive and anchor_rotations non-empty")
