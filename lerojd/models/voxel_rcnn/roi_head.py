"""The second stage: voxel RoI pooling from the 3D backbone levels and the refinement head (docs/voxel_rcnn.md,
section 4), with its loss.

Pooled features of all groups are concatenated per grid point and flattened grid-point-major (G^3 x C);
shared FC layers (Linear without bias + BN + ReLU, dropout between them), then two branches of the same
form ending in a Linear: the IoU-guided score (1 logit per RoI, class-agnostic) and the box residual
(7 values, the ResidualCoder against the RoI with its centre and yaw set to 0: the canonical frame).
Initialisation as OpenPCDet's VoxelRCNNHead (Xavier-normal FC layers; score N(0, 0.01), residual
N(0, 0.001), zero biases).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lerojd.models.parts.box_coder import decode_boxes, encode_boxes
from lerojd.models.parts.losses import smooth_l1
from lerojd.models.voxel_rcnn.config import LEVEL_STRIDES, VoxelRCNNConfig
from lerojd.models.voxel_rcnn.proposals import corner_loss
from lerojd.ops.sparse_conv import SparseVolume
from lerojd.ops.voxel_roi_pool import NeighborVoxelPool, query_voxel_coords, roi_grid_points, rotate_z, voxel_centres


def _fc_stack(c_in: int, widths: tuple[int, ...], dropout: float) -> tuple[nn.Sequential, int]:
    layers: list[nn.Module] = []
    for k, c in enumerate(widths):
        layers += [nn.Linear(c_in, c, bias=False), nn.BatchNorm1d(c), nn.ReLU()]
        if k != len(widths) - 1 and dropout > 0:
            layers.append(nn.Dropout(dropout))
        c_in = c
    return nn.Sequential(*layers), c_in


def local_anchors(rois: Tensor) -> Tensor:
    """RoIs (R, 7) with centre and yaw zeroed: the reference of the canonical-frame residuals."""
    return torch.cat([torch.zeros_like(rois[:, :3]), rois[:, 3:6], torch.zeros_like(rois[:, 6:])], dim=1)


def decode_refined(reg: Tensor, rois: Tensor) -> Tensor:
    """Residuals (R, 7) of RoIs (R, 7) -> refined boxes (R, 7), radar frame."""
    local = decode_boxes(reg, local_anchors(rois))
    centre = rotate_z(local[:, None, 0:3], rois[:, 6])[:, 0] + rois[:, 0:3]
    return torch.cat([centre, local[:, 3:6], local[:, 6:7] + rois[:, 6:7]], dim=1)


class RoIHead(nn.Module):
    """Stage 5: RoIs + backbone levels -> IoU score logit (R,) and box residual (R, 7) per RoI."""

    def __init__(self, cfg: VoxelRCNNConfig):
        super().__init__()
        self.cfg = cfg
        self.pools = nn.ModuleList([
            NeighborVoxelPool(cfg.backbone_channels[g.level - 1], g.channels, g.query_range, g.radius, g.nsample)
            for g in cfg.roi_pool])
        c_pool = sum(g.channels[1] for g in cfg.roi_pool) * cfg.roi_grid_size ** 3
        self.shared, c = _fc_stack(c_pool, cfg.shared_fc, cfg.dropout)
        self.cls_fc, c_cls = _fc_stack(c, cfg.cls_fc, cfg.dropout)
        self.reg_fc, c_reg = _fc_stack(c, cfg.reg_fc, cfg.dropout)
        self.cls_out = nn.Linear(c_cls, 1)
        self.reg_out = nn.Linear(c_reg, 7)
        for stack in (self.shared, self.cls_fc, self.reg_fc):
            for m in stack:
                if isinstance(m, nn.Linear):
                    nn.init.xavier_normal_(m.weight)
        nn.init.normal_(self.cls_out.weight, 0.0, 0.01)
        nn.init.normal_(self.reg_out.weight, 0.0, 0.001)
        nn.init.zeros_(self.cls_out.bias)
        nn.init.zeros_(self.reg_out.bias)

    def pool(self, levels: dict[int, SparseVolume], rois: Tensor, roi_batch: Tensor) -> Tensor:
        """Pooled features (R, G^3 * sum c_out) of RoIs (R, 7) in frames roi_batch (R,)."""
        c, g3 = self.cfg, self.cfg.roi_grid_size ** 3
        points = roi_grid_points(rois.float(), c.roi_grid_size)  # (R, G^3, 3)
        flat = points.reshape(-1, 3)
        sample = roi_batch.repeat_interleave(g3)
        centres, queries, out = {}, {}, []
        for group, pool in zip(c.roi_pool, self.pools, strict=True):
            vol, stride = levels[group.level], LEVEL_STRIDES[group.level]
            if group.level not in centres:  # shared by the groups of a level
                centres[group.level] = voxel_centres(vol.coords, stride, c.voxel_size, c.point_cloud_range)
                queries[group.level] = query_voxel_coords(flat, sample, stride, c.voxel_size, c.point_cloud_range)
            size = tuple(s * stride for s in c.voxel_size)
            out.append(pool(vol.features, vol.coords, centres[group.level], vol.shape, size, flat,
                            queries[group.level]))
        return torch.cat(out, dim=1).reshape(rois.shape[0], -1)

    def forward(self, levels: dict[int, SparseVolume], rois: Tensor, roi_batch: Tensor) -> tuple[Tensor, Tensor]:
        shared = self.shared(self.pool(levels, rois, roi_batch))
        return self.cls_out(self.cls_fc(shared))[:, 0], self.reg_out(self.reg_fc(shared))


def rcnn_loss(cls_logit: Tensor, reg: Tensor, rois: Tensor, targets: dict[str, Tensor], cfg: VoxelRCNNConfig,
              code_weights: Tensor) -> dict[str, Tensor]:
    """The RoI head's loss terms (weighted), float32 inputs.

    cls_logit (R,), reg (R, 7), rois (R, 7), targets from `proposals.roi_targets`. "rcnn_cls": binary
    cross-entropy against the IoU-guided targets, mean over the RoIs; "rcnn_reg": smooth-L1 of the
    canonical-frame residuals on the regression RoIs, over their number; "rcnn_corner": the corner loss of
    the refined boxes on those RoIs, their mean.
    """
    cls = F.binary_cross_entropy_with_logits(cls_logit, targets["cls"], reduction="mean") * cfg.rcnn_cls_weight
    fg = targets["reg_mask"]
    n_fg = max(int(fg.sum()), 1)
    tgt = encode_boxes(targets["gt_canonical"][fg], local_anchors(rois[fg]))
    reg_loss = smooth_l1((reg[fg] - tgt) * code_weights, cfg.smooth_l1_beta).sum() / n_fg * cfg.rcnn_reg_weight
    corner = reg.new_zeros(())
    if bool(fg.any()):
        corner = corner_loss(decode_refined(reg[fg], rois[fg]), targets["gt"][fg]).mean() * cfg.rcnn_corner_weight
    return {"rcnn_cls": cls, "rcnn_reg": reg_loss, "rcnn_corner": corner}
