"""Typed DSVT-P configuration (`config/models/dsvt_p.yaml`, two scales; docs/dsvt.md lists every key's source).

Loaded through `lerojd.models.registry.load_model_config`: the YAML's `base` block is the paper scale (the
LEROjD supplementary table "Parameters used for DSVT-P" on top of the release's `VoD_student/DSVT.yaml`, itself
OpenPCDet's Waymo `dsvt_pillar.yaml`), `scales.small` overrides keys for a 2-core CPU. Unknown keys and
inconsistent values stop with a `ConfigError` naming the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from lerojd.config import build_dataclass
from lerojd.data.features import FEATURES
from lerojd.errors import ConfigError
from lerojd.models.parts.config_io import DetectorConfigIO, check_class_order, grid_size

HEAD_CODES = {"center": 2, "center_z": 1, "dim": 3, "rot": 2}  # regression maps of the CenterHead, in code order


@dataclass(frozen=True)
class DSVTConfig(DetectorConfigIO):
    """Every hyper-parameter of the DSVT-P detector; defaults are the `paper` scale (docs/dsvt.md, section 4)."""

    DETECTOR: ClassVar[str] = "dsvt_p"  # its name in lerojd.models.registry

    # --- pillars and the dynamic pillar VFE ---
    point_cloud_range: tuple[float, ...] = (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)  # xmin ymin zmin xmax ymax zmax (m)
    pillar_size: tuple[float, ...] = (51.2 / 252, 51.2 / 252, 5.0)  # (dx, dy, dz) m; dz spans the z range
    class_names: tuple[str, ...] = ("Car", "Pedestrian", "Cyclist")  # class id 0, 1, 2 (label order)
    vfe_features: tuple[str, ...] = ("x", "y", "z", "rcs", "v_r_comp", "time", "intensity")  # raw point columns
    max_points_per_pillar: int = 0  # 0: every point (DSVT's dynamic VFE); > 0: the first ones, radar first
    vfe_filters: tuple[int, ...] = (192, 192)  # PFN widths; every layer but the last concatenates its pillar max
    bn_eps: float = 1e-3  # BatchNorm eps of the VFE, BEV backbone and head
    bn_momentum: float = 0.01  # BatchNorm momentum of the same
    # --- the sparse transformer, one entry per stage ---
    d_model: int = 192  # token width (every stage: the attention pooling keeps it)
    set_size: tuple[int, ...] = (36,)  # pillars per set
    num_blocks: tuple[int, ...] = (4,)  # DSVT blocks per stage (each: an x-major and a y-major set attention)
    num_heads: tuple[int, ...] = (8,)  # attention heads
    dim_feedforward: tuple[int, ...] = (384,)  # hidden width of the feed-forward net
    window_shape: tuple[tuple[int, ...], ...] = ((12, 12, 1),)  # window (wx, wy, wz) in pillars of that stage
    hybrid_factor: tuple[int, ...] = (2, 2, 1)  # the shifted partition's windows are window_shape * this
    shifts: tuple[tuple[tuple[int, ...], ...], ...] = (((0, 0, 0), (6, 6, 0)),)  # per stage: (unshifted, shifted)
    downsample_stride: tuple[tuple[int, ...], ...] = ()  # (sx, sy, sz) between consecutive stages
    dropout: float = 0.0  # attention dropout
    activation: str = "gelu"  # of the feed-forward net: "gelu" or "relu"
    normalize_pos: bool = False  # scale in-window positions to [-pi, pi] before the position embedding
    # --- BEV backbone (BaseBEVResBackbone) ---
    layer_nums: tuple[int, ...] = (1, 2, 2)  # residual blocks per level after its first (strided) one
    layer_strides: tuple[int, ...] = (1, 2, 2)  # stride of each level's first block
    num_filters: tuple[int, ...] = (128, 128, 256)  # channels of each level
    upsample_strides: tuple[int, ...] = (1, 2, 4)  # transposed-conv stride bringing each level to one map
    num_upsample_filters: tuple[int, ...] = (128, 128, 128)  # channels of each upsampled map (sum: 384)
    # --- CenterHead ---
    shared_conv_channel: int = 64  # width of the shared 3x3 conv and of every separate head
    num_hm_conv: int = 2  # convs of the heatmap head (the last one outputs the classes)
    head_num_conv: int = 2  # convs of each regression head
    hm_init_bias: float = -2.19  # initial heatmap logit: sigmoid(-2.19) = 0.1
    iou_head: bool = True  # an IoU-prediction map (trained by the IoU loss, used to rectify scores)
    num_max_objs: int = 500  # ground-truth boxes per frame and class group the targets keep
    gaussian_overlap: float = 0.1  # min_overlap of the CornerNet gaussian radius
    min_radius: int = 2  # gaussian radius floor, in feature-map cells
    cls_weight: float = 1.0  # heatmap focal loss weight
    loc_weight: float = 2.0  # box L1 loss weight (and of the DIoU loss)
    code_weights: tuple[float, ...] = (1.0,) * 8  # per-code L1 weights: dx dy z log(l w h) cos sin
    iou_reg_loss: bool = True  # add the DIoU regression loss
    # --- post-processing ---
    score_thresh: float = 0.1  # keep top-k candidates whose heatmap score exceeds this
    post_center_limit_range: tuple[float, ...] = (-80.0, -80.0, -10.0, 80.0, 80.0, 10.0)  # centre box (m)
    max_obj_per_sample: int = 500  # top-k candidates taken from the heatmap per frame
    use_iou_to_rectify_score: bool = True  # score^(1 - r) * iou^r before NMS
    iou_rectifier: tuple[float, ...] = (0.68, 0.71, 0.65)  # r per class
    nms_thresh: float = 0.01  # class-agnostic rotated BEV IoU above which a box is suppressed
    nms_pre_max: int = 4096  # candidates entering NMS
    nms_post_max: int = 500  # detections kept per frame
    feature_columns: tuple[str, ...] = field(default=FEATURES, repr=False)  # the input point layout (fixed)

    # --- derived values ---
    @property
    def grid_size(self) -> tuple[int, int, int]:
        """Pillars along (x, y, z), the sparse shape of the first stage."""
        return grid_size(self.point_cloud_range, self.pillar_size)

    @property
    def num_stages(self) -> int:
        return len(self.set_size)

    @property
    def stage_shapes(self) -> tuple[tuple[int, int], ...]:
        """(nx, ny) of each stage's sparse grid (the first is the pillar grid)."""
        nx, ny, _ = self.grid_size
        shapes = [(nx, ny)]
        for sx, sy, _ in self.downsample_stride:
            shapes.append((math.ceil(shapes[-1][0] / sx), math.ceil(shapes[-1][1] / sy)))
        return tuple(shapes)

    @property
    def bev_stride(self) -> int:
        """Pillars per cell of the BEV canvas (the last stage's grid)."""
        return math.prod(s[0] for s in self.downsample_stride)

    @property
    def feature_stride(self) -> int:
        """Pillars per cell of the head's feature map."""
        return self.bev_stride * self.layer_strides[0] // self.upsample_strides[0]

    @property
    def feature_map_size(self) -> tuple[int, int]:
        """(H, W) of the head's map: rows along y, columns along x."""
        nx, ny, _ = self.grid_size
        return ny // self.feature_stride, nx // self.feature_stride

    @property
    def num_classes(self) -> int:
        return len(self.class_names)

    def __post_init__(self) -> None:
        _validate(self)

    @classmethod
    def from_yaml(cls, merged: dict[str, Any], where: str) -> DSVTConfig:
        if "feature_columns" in merged:
            raise ConfigError(f"{where}: key 'feature_columns' is fixed (the common point layout)")
        return build_dataclass(cls, merged, where)


def _lengths(cfg: DSVTConfig, key: str, n: int) -> None:
    if len(getattr(cfg, key)) != n:
        raise ValueError(f"key {key!r}: expected {n} values, got {len(getattr(cfg, key))}")


def _validate(cfg: DSVTConfig) -> None:
    """ValueError naming the key (build_dataclass turns it into a ConfigError naming the file)."""
    _lengths(cfg, "point_cloud_range", 6)
    _lengths(cfg, "pillar_size", 3)
    r, s = cfg.point_cloud_range, cfg.pillar_size
    for i, axis in enumerate("xyz"):
        if r[i + 3] <= r[i] or s[i] <= 0:
            raise ValueError(f"key 'pillar_size': empty range or non-positive size along {axis}")
        n = (r[i + 3] - r[i]) / s[i]
        if abs(n - round(n)) > 1e-4:
            raise ValueError(f"key 'pillar_size': {s[i]} does not divide the {axis} range {r[i]}..{r[i + 3]}")
    if cfg.grid_size[2] != 1:
        raise ValueError("key 'pillar_size': a pillar spans the whole z range (pillar_size[2] = zmax - zmin)")
    bad = [f for f in cfg.vfe_features if f not in FEATURES]
    if bad:
        raise ValueError(f"key 'vfe_features': unknown column(s) {bad}; known: {list(FEATURES)}")
    check_class_order(cfg.class_names, "class_names")
    if cfg.max_points_per_pillar < 0:
        raise ValueError("key 'max_points_per_pillar': 0 (no cap) or a positive cap")
    if not cfg.vfe_filters or min(cfg.vfe_filters) < 1 or any(f % 2 for f in cfg.vfe_filters[:-1]):
        raise ValueError("key 'vfe_filters': positive widths, even for every layer but the last")
    if cfg.vfe_filters[-1] != cfg.d_model:
        raise ValueError(f"key 'vfe_filters': the last width is the token width d_model {cfg.d_model}")
    n = cfg.num_stages
    for key in ("set_size", "num_blocks", "num_heads", "dim_feedforward", "window_shape", "shifts"):
        _lengths(cfg, key, n)
    if n < 1:
        raise ValueError("key 'set_size': at least one stage")
    _lengths(cfg, "downsample_stride", n - 1)
    _lengths(cfg, "hybrid_factor", 3)
    if min(cfg.set_size + cfg.num_blocks + cfg.dim_feedforward) < 1:
        raise ValueError("keys 'set_size', 'num_blocks', 'dim_feedforward' must be positive")
    if any(cfg.d_model % h for h in cfg.num_heads) or min(cfg.num_heads) < 1:
        raise ValueError(f"key 'num_heads': each must divide d_model {cfg.d_model}")
    for i, w in enumerate(cfg.window_shape):
        if len(w) != 3 or min(w) < 1 or w[2] != 1:
            raise ValueError(f"key 'window_shape[{i}]': expected (wx, wy, 1) with wx, wy >= 1 (pillar mode)")
    if cfg.hybrid_factor[2] != 1 or min(cfg.hybrid_factor) < 1:
        raise ValueError("key 'hybrid_factor': expected (hx, hy, 1) with hx, hy >= 1")
    for i, pair in enumerate(cfg.shifts):
        if len(pair) != 2 or any(len(t) != 3 or min(t) < 0 for t in pair):
            raise ValueError(f"key 'shifts[{i}]': expected two non-negative (sx, sy, 0) shifts")
    shapes = [cfg.grid_size[:2]]
    for i, st in enumerate(cfg.downsample_stride):
        if len(st) != 3 or min(st) < 1 or st[2] != 1:
            raise ValueError(f"key 'downsample_stride[{i}]': expected (sx, sy, 1) with sx, sy >= 1")
        if st[0] != st[1] or shapes[-1][0] % st[0] or shapes[-1][1] % st[1]:
            raise ValueError(f"key 'downsample_stride[{i}]': equal strides that divide the grid {shapes[-1]}")
        shapes.append((shapes[-1][0] // st[0], shapes[-1][1] // st[1]))
    if cfg.activation not in ("gelu", "relu"):
        raise ValueError(f"key 'activation': {cfg.activation!r} is not gelu or relu")
    levels = len(cfg.layer_nums)
    if levels == 0 or not (len(cfg.layer_strides) == len(cfg.num_filters) == len(cfg.upsample_strides)
                           == len(cfg.num_upsample_filters) == levels):
        raise ValueError("keys 'layer_nums', 'layer_strides', 'num_filters', 'upsample_strides', "
                         "'num_upsample_filters' must have the same non-zero length")
    strides = [math.prod(cfg.layer_strides[: i + 1]) for i in range(levels)]
    out = {st / up for st, up in zip(strides, cfg.upsample_strides, strict=True)}
    if len(out) != 1 or cfg.layer_strides[0] % cfg.upsample_strides[0]:
        raise ValueError(f"key 'upsample_strides': every level must reach the same stride (got {sorted(out)})")
    if shapes[-1][0] % strides[-1] or shapes[-1][1] % strides[-1]:
        raise ValueError(f"key 'layer_strides': the BEV grid {shapes[-1]} must be divisible by {strides[-1]}")
    _lengths(cfg, "code_weights", sum(HEAD_CODES.values()))
    _lengths(cfg, "iou_rectifier", cfg.num_classes)
    _lengths(cfg, "post_center_limit_range", 6)
    if min(cfg.shared_conv_channel, cfg.num_hm_conv, cfg.head_num_conv, cfg.num_max_objs, cfg.min_radius,
           cfg.max_obj_per_sample, cfg.nms_pre_max, cfg.nms_post_max) < 1:
        raise ValueError("head sizes, num_max_objs, min_radius and the NMS limits must be positive")
    if not 0.0 < cfg.gaussian_overlap < 1.0:
        raise ValueError("key 'gaussian_overlap': expected a value in (0, 1)")
    if cfg.use_iou_to_rectify_score and not cfg.iou_head:
        raise ValueError("key 'use_iou_to_rectify_score': needs iou_head: true")
