"""The assembled Voxel R-CNN: voxels -> mean VFE -> 3D sparse backbone -> height compression -> BEV backbone
-> anchor RPN -> proposals -> voxel RoI pooling -> refinement head (docs/voxel_rcnn.md).

`forward` returns the RPN's raw maps (the PointPillars layout), the BEV features, the RoIs it refined and
the RoI head's raw outputs. In training it samples the RoIs against batch["gt_boxes"] (the proposal
targets); `loss` recomputes their targets against the boxes it is given, so a caller may pass another
box set to both. `decode` turns the refined boxes into detections.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from lerojd.models.parts.anchors import register_anchor_buffers
from lerojd.models.parts.backbone import BaseBEVBackbone
from lerojd.models.parts.head import AnchorHead
from lerojd.models.parts.losses import anchor_head_loss, flat_anchor_maps
from lerojd.models.parts.postprocess import decode_with_direction
from lerojd.models.voxel_rcnn.backbone3d import MeanVFE, VoxelBackbone8x, height_compression
from lerojd.models.voxel_rcnn.config import VoxelRCNNConfig
from lerojd.models.voxel_rcnn.proposals import bounded_rotated_nms, roi_targets, sample_rois, select_proposals
from lerojd.models.voxel_rcnn.roi_head import RoIHead, decode_refined, rcnn_loss
from lerojd.ops.sparse_conv import SparseVolume
from lerojd.runtime.precision import autocast


class Detector(nn.Module):
    """Voxel R-CNN (OpenPCDet's KITTI configuration, 3 classes), radar frame in and out."""

    def __init__(self, cfg: VoxelRCNNConfig):
        super().__init__()
        self.cfg = cfg
        self.vfe = MeanVFE(cfg.point_cloud_range, cfg.voxel_size, cfg.max_points_per_voxel, cfg.max_voxels_train,
                           cfg.max_voxels_eval, cfg.radar_priority, cfg.vfe_columns)
        self.backbone3d = VoxelBackbone8x(self.vfe.out_channels, cfg.backbone_channels, cfg.backbone_subm_layers,
                                          cfg.backbone_out_channels, cfg.bn_eps, cfg.bn_momentum)
        self.backbone = BaseBEVBackbone(cfg.bev_channels, cfg.layer_nums, cfg.layer_strides, cfg.num_filters,
                                        cfg.upsample_strides, cfg.num_upsample_filters, cfg.bn_eps, cfg.bn_momentum)
        self.backbone.to(memory_format=torch.channels_last)
        self.head = AnchorHead(self.backbone.out_channels, cfg.anchors_per_location, cfg.num_classes,
                               cfg.num_dir_bins, cfg.cls_prior)
        self.roi_head = RoIHead(cfg)
        register_anchor_buffers(self, cfg)
        self.register_buffer("rcnn_code_weights", torch.tensor(cfg.rcnn_code_weights), persistent=False)
        self.precision = "fp32"  # "fp32" or "bf16" (lerojd.runtime.precision), set by whoever runs the model

    def forward(self, batch: dict[str, Any]) -> dict[str, Tensor]:
        """batch["points"] (N, 10) [sample index, common layout] radar frame (and, in training,
        batch["gt_boxes"] (B, G, 8)) -> {"cls", "box", "dir": RPN maps (B, H, W, A*K / A*7 / A*bins) float32,
        "bev_features": (B, C, H, W) compute dtype, "rois": (R, 7) float32, "roi_batch": (R,) frame index,
        "roi_labels": (R,) class 0..K-1, "rcnn_cls": (R,) score logits, "rcnn_reg": (R, 7) residuals}."""
        c = self.cfg
        batch_size = len(batch["frames"])
        feats, coords = self.vfe(batch["points"])
        device = feats.device
        with autocast(self.precision, device):  # the mean VFE's averages stay float32 (lerojd.runtime.precision)
            levels, out = self.backbone3d(SparseVolume(feats, coords, c.sparse_shape, batch_size))
            bev = self.backbone(height_compression(out))
            rpn = self.head(bev)
        rpn = {k: v.to(torch.float32, memory_format=torch.contiguous_format) for k, v in rpn.items()}
        with torch.no_grad():
            rois, roi_labels, valid = self._rois(rpn, batch)
        roi_batch = torch.arange(batch_size, device=device).repeat_interleave(rois.shape[1])
        keep = valid.reshape(-1)  # the real proposals (padding rows are zero boxes)
        rois, roi_labels, roi_batch = rois.reshape(-1, 7)[keep], roi_labels.reshape(-1)[keep], roi_batch[keep]
        with autocast(self.precision, device):
            rcnn_cls, rcnn_reg = self.roi_head(levels, rois, roi_batch)
        return {**rpn, "bev_features": bev, "rois": rois, "roi_batch": roi_batch, "roi_labels": roi_labels,
                "rcnn_cls": rcnn_cls.float(), "rcnn_reg": rcnn_reg.float()}

    def _rois(self, rpn: dict[str, Tensor], batch: dict[str, Any]) -> tuple[Tensor, Tensor, Tensor]:
        """RoIs (B, P, 7), their classes (B, P) and validity (B, P): NMS of the RPN boxes, then (training) the
        RoI sampling."""
        c = self.cfg
        cls_preds, box_preds, dir_preds = flat_anchor_maps(rpn, self.cfg.num_classes, self.cfg.num_dir_bins)
        boxes = decode_with_direction(box_preds, dir_preds, self.anchors, c.dir_offset, c.dir_limit_offset,
                                      c.num_dir_bins)
        if not self.training:
            rois, _, labels, valid = select_proposals(boxes, cls_preds, c.proposal_pre_eval, c.proposal_post_eval,
                                                      c.proposal_nms_eval)
            return rois, labels, valid
        if "gt_boxes" not in batch:
            raise ValueError("Voxel R-CNN in training mode samples its RoIs against batch['gt_boxes']")
        rois, _, labels, valid = select_proposals(boxes, cls_preds, c.proposal_pre_train, c.proposal_post_train,
                                                  c.proposal_nms_train)
        rois, labels = sample_rois(rois, labels, valid, batch["gt_boxes"], roi_per_image=c.roi_per_image,
                                   fg_ratio=c.fg_ratio, reg_fg_thresh=c.reg_fg_thresh, cls_fg_thresh=c.cls_fg_thresh,
                                   cls_bg_thresh_lo=c.cls_bg_thresh_lo, hard_bg_ratio=c.hard_bg_ratio)
        return rois, labels, torch.ones_like(labels, dtype=torch.bool)

    def weighted_loss(self, preds: dict[str, Tensor], gt_boxes: Tensor, lambda_cls: float = 1.0,
                      lambda_reg: float = 1.0) -> tuple[Tensor, dict[str, Tensor]]:
        """Detection loss against gt_boxes (B, G, 8), the classification terms (RPN focal, RoI score) scaled by
        lambda_cls and the regression terms (RPN box + direction, RoI residual + corner) by lambda_reg
        (lerojd.kd's L_cls and L_reg) -> (scalar, {"cls", "loc", "dir", "rcnn_cls", "rcnn_reg", "rcnn_corner"})."""
        c = self.cfg
        with torch.no_grad():
            targets = roi_targets(preds["rois"], preds["roi_labels"], preds["roi_batch"], gt_boxes,
                                  reg_fg_thresh=c.reg_fg_thresh, cls_fg_thresh=c.cls_fg_thresh,
                                  cls_bg_thresh=c.cls_bg_thresh)
        _, parts = anchor_head_loss(self, preds, gt_boxes, lambda_cls, lambda_reg)
        rcnn = rcnn_loss(preds["rcnn_cls"], preds["rcnn_reg"], preds["rois"], targets, c, self.rcnn_code_weights)
        parts = {**parts, "rcnn_cls": rcnn["rcnn_cls"] * lambda_cls, "rcnn_reg": rcnn["rcnn_reg"] * lambda_reg,
                 "rcnn_corner": rcnn["rcnn_corner"] * lambda_reg}
        return sum(parts.values()), parts  # type: ignore[return-value]

    def loss(self, preds: dict[str, Tensor], batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """RPN loss + RoI head loss against batch["gt_boxes"] (B, G, 8) -> (scalar, its parts as floats)."""
        total, parts = self.weighted_loss(preds, batch["gt_boxes"])
        return total, {k: float(v.detach()) for k, v in parts.items()}

    @torch.no_grad()
    def decode(self, preds: dict[str, Tensor]) -> list[dict[str, Tensor]]:
        """Raw outputs -> per frame {"boxes": (D, 7) radar frame, "scores": (D,), "labels": (D,) 0..K-1}: the
        refined boxes, scored by the sigmoid of the IoU branch, labelled with their RoI's class, after the
        score threshold, top-k and class-agnostic rotated NMS."""
        c = self.cfg
        boxes = decode_refined(preds["rcnn_reg"], preds["rois"])
        scores = torch.sigmoid(preds["rcnn_cls"])
        out = []
        for i in range(preds["cls"].shape[0]):
            m = (preds["roi_batch"] == i) & (scores >= c.score_thresh)
            b, s, lab = boxes[m], scores[m], preds["roi_labels"][m]
            top = torch.topk(s, k=min(c.nms_pre_max, s.numel())).indices
            keep = top[bounded_rotated_nms(b[top], s[top], c.nms_thresh, max_keep=c.nms_post_max)]
            out.append({"boxes": b[keep].float(), "scores": s[keep].float(), "labels": lab[keep].long()})
        return out
