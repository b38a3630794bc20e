"""The assembled PointPillars detector: pillars -> VFE -> scatter -> BEV backbone -> anchor head.

`forward` returns raw head outputs (plus the BEV features the KD losses need); `loss` assigns targets
and computes the detection loss; `decode` turns raw outputs into per-frame detections. Assignment,
losses, decoding and NMS are the pure functions of `targets`, `losses` and `postprocess`.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from lerojd.models.anchors import anchor_class_ids, generate_anchors
from lerojd.models.backbone import BaseBEVBackbone
from lerojd.models.config import ModelConfig
from lerojd.models.head import AnchorHead
from lerojd.models.losses import detection_loss
from lerojd.models.pillars import Pillarizer
from lerojd.models.postprocess import decode_with_direction, select_detections
from lerojd.models.scatter import PointPillarScatter
from lerojd.models.targets import assign_targets
from lerojd.models.vfe import PillarVFE
from lerojd.precision import autocast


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
        sizes = torch.tensor([a.size for a in cfg.anchors], dtype=torch.float32)
        bottoms = torch.tensor([a.bottom_height for a in cfg.anchors], dtype=torch.float32)
        rotations = torch.tensor(cfg.anchor_rotations, dtype=torch.float32)
        anchors = generate_anchors(cfg.feature_map_size, cfg.point_cloud_range, sizes, bottoms, rotations)
        # derived from the config, so not saved in checkpoints (persistent=False); they move with .to(device)
        self.register_buffer("anchors", anchors.view(-1, 7), persistent=False)
        self.anchor_grid = (*cfg.feature_map_size, cfg.anchors_per_location)  # (H, W, A) of `anchors`
        self.register_buffer("anchor_classes", anchor_class_ids(cfg.feature_map_size, cfg.num_classes,
                                                                len(cfg.anchor_rotations)), persistent=False)
        self.register_buffer("matched", torch.tensor([a.matched_threshold for a in cfg.anchors]), persistent=False)
        self.register_buffer("unmatched", torch.tensor([a.unmatched_threshold for a in cfg.anchors]),
                             persistent=False)
        self.register_buffer("code_weights", torch.tensor(cfg.code_weights), persistent=False)
        # "fp32" or "bf16" (lerojd.precision): set by whoever runs the model, not part of the weights
        self.precision = "fp32"

    def forward(self, batch: dict[str, Any]) -> dict[str, Tensor]:
        """batch["points"] (N, 10) [sample index, common layout], radar frame ->
        {"cls": (B, H, W, A*K), "box": (B, H, W, A*7), "dir": (B, H, W, A*bins), "bev_features": (B, C, H, W)}
        with B = len(batch["frames"]). The head maps are float32 whatever `self.precision`; "bev_features" is
        in the compute dtype (bfloat16 under bf16) and channels-last memory format."""
        batch_size = len(batch["frames"])
        pillars = self.pillarizer(batch["points"])
        features = self.vfe(pillars)  # float32: its 13-wide matmuls are slower in bf16 (lerojd.precision)
        with autocast(self.precision, pillars.features.device):
            canvas = self.scatter(features, pillars.coords, batch_size)
            bev = self.backbone(canvas)
            out = self.head(bev)
        # float32 and contiguous: the losses and decoding reshape the maps (the head's are views of one matmul)
        out = {k: v.to(torch.float32, memory_format=torch.contiguous_format) for k, v in out.items()}
        return {**out, "bev_features": bev}

    def _flat(self, preds: dict[str, Tensor]) -> tuple[Tensor, Tensor, Tensor]:
        """Head maps -> (B, N_anchors, K), (B, N_anchors, 7), (B, N_anchors, bins) in the anchor order."""
        b = preds["cls"].shape[0]
        return (preds["cls"].reshape(b, -1, self.cfg.num_classes), preds["box"].reshape(b, -1, 7),
                preds["dir"].reshape(b, -1, self.cfg.num_dir_bins))

    def loss(self, preds: dict[str, Tensor], batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """Detection loss against batch["gt_boxes"] (B, G, 8) radar frame -> (scalar, {"cls", "loc", "dir"})."""
        cls_preds, box_preds, dir_preds = self._flat(preds)
        with torch.no_grad():
            labels, box_targets = assign_targets(self.anchors, self.anchor_grid, self.anchor_classes, batch["gt_boxes"],
                                                 self.matched, self.unmatched)
        c = self.cfg
        total, parts = detection_loss(
            cls_preds, box_preds, dir_preds, labels, box_targets, self.anchors, num_classes=c.num_classes,
            focal_alpha=c.focal_alpha, focal_gamma=c.focal_gamma, smooth_l1_beta=c.smooth_l1_beta,
            code_weights=self.code_weights, dir_offset=c.dir_offset, num_dir_bins=c.num_dir_bins,
            cls_weight=c.cls_weight, loc_weight=c.loc_weight, dir_weight=c.dir_weight)
        return total, {k: float(v.detach()) for k, v in parts.items()}

    @torch.no_grad()
    def decode(self, preds: dict[str, Tensor]) -> list[dict[str, Tensor]]:
        """Raw outputs -> one dict per frame {"boxes": (D, 7) radar frame, "scores": (D,), "labels": (D,) 0..K-1}
        after the score threshold, top-k and class-agnostic rotated NMS."""
        cls_preds, box_preds, dir_preds = self._flat(preds)
        c = self.cfg
        boxes = decode_with_direction(box_preds.float(), dir_preds, self.anchors, c.dir_offset, c.dir_limit_offset,
                                      c.num_dir_bins)
        return [select_detections(boxes[i], cls_preds[i].float(), c.score_thresh, c.nms_pre_max, c.nms_thresh,
                                  c.nms_post_max) for i in range(boxes.shape[0])]


CONFIG = ModelConfig  # lerojd.models.registry: this module's config class
