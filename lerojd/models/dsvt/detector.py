"""The assembled DSVT-P detector: dynamic pillar VFE -> DSVT -> BEV scatter -> BEV residual backbone ->
CenterHead, radar frame in and out (docs/dsvt.md)."""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from lerojd.models.dsvt.bev_backbone import BEVResBackbone
from lerojd.models.dsvt.center_head import CenterHead, center_loss, decode_center
from lerojd.models.dsvt.center_targets import center_targets
from lerojd.models.dsvt.config import DSVTConfig
from lerojd.models.dsvt.transformer import DSVT
from lerojd.models.dsvt.vfe import DynamicPillarVFE
from lerojd.models.parts.scatter import PointPillarScatter
from lerojd.runtime.precision import autocast


class Detector(nn.Module):
    """DSVT-P with a CenterHead (the release's VoD DSVT configuration)."""

    def __init__(self, cfg: DSVTConfig):
        super().__init__()
        self.cfg = cfg
        self.vfe = DynamicPillarVFE(cfg.vfe_columns, cfg.vfe_filters, cfg.point_cloud_range, cfg.pillar_size,
                                    cfg.bn_eps, cfg.bn_momentum, cfg.max_points_per_pillar)
        self.dsvt = DSVT(cfg)
        nx, ny = cfg.stage_shapes[-1]
        self.scatter = PointPillarScatter((nx, ny, 1))
        self.backbone = BEVResBackbone(cfg.d_model, cfg.layer_nums, cfg.layer_strides, cfg.num_filters,
                                       cfg.upsample_strides, cfg.num_upsample_filters, cfg.bn_eps, cfg.bn_momentum)
        self.backbone.to(memory_format=torch.channels_last)  # the scatter's canvas is channels-last
        self.head = CenterHead(self.backbone.out_channels, cfg.num_classes, cfg.shared_conv_channel, cfg.num_hm_conv,
                               cfg.head_num_conv, cfg.hm_init_bias, cfg.iou_head, cfg.bn_eps, cfg.bn_momentum)
        self.head.to(memory_format=torch.channels_last)
        self.register_buffer("code_weights", torch.tensor(cfg.code_weights), persistent=False)
        self.register_buffer("iou_rectifier", torch.tensor(cfg.iou_rectifier), persistent=False)
        self.cell = (cfg.pillar_size[0] * cfg.feature_stride, cfg.pillar_size[1] * cfg.feature_stride)  # m per cell
        self.precision = "fp32"  # "fp32" or "bf16" (lerojd.runtime.precision), set by whoever runs the model

    def forward(self, batch: dict[str, Any]) -> dict[str, Tensor]:
        """batch["points"] (N, 10) [sample index, common layout], radar frame -> the head's maps
        {"hm": (B, K, H, W), "center": (B, 2, H, W), "center_z", "dim", "rot"[, "iou"]} (float32) and
        "bev_features" (B, C, H, W) (compute dtype, channels-last), B = len(batch["frames"])."""
        batch_size = len(batch["frames"])
        features, coords = self.vfe(batch["points"])  # float32, as the PointPillars VFE (lerojd.runtime.precision)
        with autocast(self.precision, features.device):
            x, coords = self.dsvt(features, coords)
            canvas = self.scatter(x, coords, batch_size)
            bev = self.backbone(canvas)
            maps = self.head(bev)
        out = {k: v.to(torch.float32, memory_format=torch.contiguous_format) for k, v in maps.items()}
        return {**out, "bev_features": bev}

    def targets(self, gt_boxes: Tensor):
        c = self.cfg
        return center_targets(gt_boxes, c.num_classes, c.feature_map_size, c.point_cloud_range, c.pillar_size,
                              c.feature_stride, c.num_max_objs, c.gaussian_overlap, c.min_radius)

    def loss(self, preds: dict[str, Tensor], batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """Detection loss against batch["gt_boxes"] (B, G, 8) radar frame -> (scalar, {"hm", "loc", "iou",
        "iou_reg"})."""
        total, parts = self.weighted_loss(preds, batch["gt_boxes"])
        return total, {k: float(v.detach()) for k, v in parts.items()}

    def weighted_loss(self, preds: dict[str, Tensor], gt_boxes: Tensor, lambda_cls: float = 1.0,
                      lambda_reg: float = 1.0) -> tuple[Tensor, dict[str, Tensor]]:
        """The detection loss with its classification part ("hm") scaled by lambda_cls and its regression parts
        ("loc", "iou", "iou_reg") by lambda_reg (the paper's KD objective, lerojd.kd.distill) -> (scalar,
        {name: tensor})."""
        with torch.no_grad():
            targets = self.targets(gt_boxes)
        c = self.cfg
        _, parts = center_loss(preds, targets, code_weights=self.code_weights, cls_weight=c.cls_weight,
                               loc_weight=c.loc_weight, iou_reg_loss=c.iou_reg_loss,
                               point_cloud_range=c.point_cloud_range, cell=self.cell)
        parts = {k: v * (lambda_cls if k == "hm" else lambda_reg) for k, v in parts.items()}
        return sum(parts.values()), parts

    @torch.no_grad()
    def decode(self, preds: dict[str, Tensor]) -> list[dict[str, Tensor]]:
        """Maps -> one dict per frame {"boxes": (D, 7) radar frame, "scores": (D,), "labels": (D,) 0..K-1}."""
        c = self.cfg
        return decode_center(preds, point_cloud_range=c.point_cloud_range, cell=self.cell,
                             max_objects=c.max_obj_per_sample, score_thresh=c.score_thresh,
                             post_center_limit_range=c.post_center_limit_range,
                             iou_rectifier=self.iou_rectifier if c.use_iou_to_rectify_score else None,
                             nms_thresh=c.nms_thresh, nms_pre_max=c.nms_pre_max, nms_post_max=c.nms_post_max)
