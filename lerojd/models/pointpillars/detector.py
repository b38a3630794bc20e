"""The assembled PointPillars detector: pillars -> VFE -> scatter -> BEV backbone -> anchor head.

`forward` returns raw head outputs (plus the BEV features the KD losses need); `loss` assigns targets
and computes the detection loss; `decode` turns raw outputs into per-frame detections. Assignment,
losses, decoding and NMS are the pure functions of `targets`, `losses` and `postprocess`.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from lerojd.models.parts.anchors import register_anchor_buffers
from lerojd.models.parts.backbone import BaseBEVBackbone
from lerojd.models.parts.head import AnchorHead
from lerojd.models.parts.losses import anchor_head_loss, flat_anchor_maps
from lerojd.models.parts.pillars import Pillarizer
from lerojd.models.parts.postprocess import decode_with_direction, select_detections
from lerojd.models.parts.scatter import PointPillarScatter
from lerojd.models.pointpillars.config import ModelConfig
from lerojd.models.pointpillars.vfe import PillarVFE
from lerojd.runtime.precision import autocast


class Detector(nn.Module):
    """PointPillars with an anchor head (VoD / OpenPCDet configuration), radar frame in and out."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.cfg = cfg
        self.pillarizer = Pillarizer(cfg.point_cloud_range, cfg.pillar_size, cfg.max_points_per_pillar,
                                     cfg.max_pillars_train, cfg.max_pillars_eval, cfg.radar_priority)
        self.vfe = PillarVFE(cfg.vfe_columns, cfg.vfe_channels, cfg.point_cloud_range, cfg.pillar_size,
                             cfg.bn_eps, cfg.bn_momentum)
        self.scatter = PointPillarScatter(cfg.grid_size)
        self.backbone = BaseBEVBackbone(self.vfe.out_channels, cfg.layer_nums, cfg.layer_strides, cfg.num_filters,
                                        cfg.upsample_strides, cfg.num_upsample_filters, cfg.bn_eps, cfg.bn_momentum)
        self.backbone.to(memory_format=torch.channels_last)  # matches the canvas; ~30 % faster on a CPU
        self.head = AnchorHead(self.backbone.out_channels, cfg.anchors_per_location, cfg.num_classes,
                               cfg.num_dir_bins, cfg.cls_prior)
        register_anchor_buffers(self, cfg)
        # "fp32" or "bf16" (lerojd.runtime.precision): set by whoever runs the model, not part of the weights
        self.precision = "fp32"

    def forward(self, batch: dict[str, Any]) -> dict[str, Tensor]:
        """batch["points"] (N, 10) [sample index, common layout], radar frame ->
        {"cls": (B, H, W, A*K), "box": (B, H, W, A*7), "dir": (B, H, W, A*bins), "bev_features": (B, C, H, W)}
        with B = len(batch["frames"]). The head maps are float32 whatever `self.precision`; "bev_features" is
        in the compute dtype (bfloat16 under bf16) and channels-last memory format."""
        batch_size = len(batch["frames"])
        pillars = self.pillarizer(batch["points"])
        features = self.vfe(pillars)  # float32: its 13-wide matmuls are slower in bf16 (lerojd.runtime.precision)
        with autocast(self.precision, pillars.features.device):
            canvas = self.scatter(features, pillars.coords, batch_size)
            bev = self.backbone(canvas)
            out = self.head(bev)
        # float32 and contiguous: the losses and decoding reshape the maps (the head's are views of one matmul)
        out = {k: v.to(torch.float32, memory_format=torch.contiguous_format) for k, v in out.items()}
        return {**out, "bev_features": bev}

    def weighted_loss(self, preds: dict[str, Tensor], gt_boxes: Tensor, lambda_cls: float = 1.0,
                      lambda_reg: float = 1.0) -> tuple[Tensor, dict[str, Tensor]]:
        """Detection loss against gt_boxes (B, G, 8) radar frame, its cls part scaled by lambda_cls and its loc
        and dir parts by lambda_reg -> (scalar, {"cls", "loc", "dir"} tensors)."""
        return anchor_head_loss(self, preds, gt_boxes, lambda_cls, lambda_reg)

    def loss(self, preds: dict[str, Tensor], batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """Detection loss against batch["gt_boxes"] (B, G, 8) radar frame -> (scalar, {"cls", "loc", "dir"})."""
        total, parts = self.weighted_loss(preds, batch["gt_boxes"])
        return total, {k: float(v.detach()) for k, v in parts.items()}

    @torch.no_grad()
    def decode(self, preds: dict[str, Tensor]) -> list[dict[str, Tensor]]:
        """Raw outputs -> one dict per frame {"boxes": (D, 7) radar frame, "scores": (D,), "labels": (D,) 0..K-1}
        after the score threshold, top-k and class-agnostic rotated NMS."""
        cls_preds, box_preds, dir_preds = flat_anchor_maps(preds, self.cfg.num_classes, self.cfg.num_dir_bins)
        c = self.cfg
        boxes = decode_with_direction(box_preds.float(), dir_preds, self.anchors, c.dir_offset, c.dir_limit_offset,
                                      c.num_dir_bins)
        return [select_detections(boxes[i], cls_preds[i].float(), c.score_thresh, c.nms_pre_max, c.nms_thresh,
                                  c.nms_post_max) for i in range(boxes.shape[0])]


