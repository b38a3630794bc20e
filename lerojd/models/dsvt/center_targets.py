"""CenterHead training targets: gaussian heatmaps and per-object regression codes (OpenPCDet's CenterHead
target assigner; docs/dsvt.md, section 2.1), vectorised over objects.

Per object (class id > 0, l > 0, w > 0; at most `num_max_objs` per frame, in label order):
- its centre on the feature map, c = (x - xmin) / (dx stride), likewise y, clamped to [0, W - 0.5] x
  [0, H - 0.5]; its cell is c_int = floor(c);
- radius r = max(min_radius, int(gaussian_radius(l / (dx stride), w / (dy stride), overlap))) cells;
- the heatmap of its class gets max(heatmap, exp(-(u^2 + v^2) / (2 sigma^2))) over the cells c_int + (u, v),
  |u|, |v| <= r, sigma = (2 r + 1) / 6 (values below float64 eps dropped, as CornerNet's gaussian2D), so the
  object's own cell is exactly 1;
- regression codes at c_int: (c - c_int) (2), z, log(l, w, h), cos(yaw), sin(yaw).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor


@dataclass(frozen=True)
class CenterTargets:
    """heatmap (B, K, H, W) float32; index (B, M) int64 cell y * W + x; mask (B, M) bool (a real object);
    codes (B, M, 8) float32; boxes (B, M, 7) the objects' boxes (radar frame)."""

    heatmap: Tensor
    index: Tensor
    mask: Tensor
    codes: Tensor
    boxes: Tensor


def gaussian_radius(height: Tensor, width: Tensor, min_overlap: float) -> Tensor:
    """CornerNet's radius (in cells) within which a box of (height, width) cells moved by the radius still has
    IoU >= min_overlap with itself: the smallest root of its three cases."""
    b1 = height + width
    c1 = width * height * (1 - min_overlap) / (1 + min_overlap)
    r1 = (b1 + torch.sqrt(b1 ** 2 - 4 * c1)) / 2
    b2 = 2 * (height + width)
    c2 = (1 - min_overlap) * width * height
    r2 = (b2 + torch.sqrt(b2 ** 2 - 16 * c2)) / 2
    a3 = 4 * min_overlap
    b3 = -2 * min_overlap * (height + width)
    c3 = (min_overlap - 1) * width * height
    r3 = (b3 + torch.sqrt(b3 ** 2 - 4 * a3 * c3)) / 2
    return torch.minimum(torch.minimum(r1, r2), r3)


def center_targets(gt_boxes: Tensor, num_classes: int, feature_map_size: tuple[int, int],
                   point_cloud_range: tuple[float, ...], pillar_size: tuple[float, ...], stride: int,
                   num_max_objs: int, gaussian_overlap: float, min_radius: int) -> CenterTargets:
    """gt_boxes (B, G, 8) radar frame (box, class id + 1; zero rows pad) -> `CenterTargets` (module docstring)."""
    device = gt_boxes.device
    b, g, _ = gt_boxes.shape
    h, w = feature_map_size
    gt = gt_boxes.float()
    real = (gt[..., 7] > 0) & (gt[..., 3] > 0) & (gt[..., 4] > 0)
    rank = torch.cumsum(real.long(), dim=1) - 1
    real &= rank < num_max_objs
    # the first M real objects of each frame, in label order
    m = int(real.sum(dim=1).max()) if g else 0
    bi, gi = real.nonzero(as_tuple=True)
    boxes = gt.new_zeros((b, m, 8))
    boxes[bi, rank[bi, gi]] = gt[bi, gi]
    mask = torch.zeros((b, m), dtype=torch.bool, device=device)
    mask[bi, rank[bi, gi]] = True

    cell_x, cell_y = pillar_size[0] * stride, pillar_size[1] * stride
    cx = ((boxes[..., 0] - point_cloud_range[0]) / cell_x).clamp(0, w - 0.5)
    cy = ((boxes[..., 1] - point_cloud_range[1]) / cell_y).clamp(0, h - 0.5)
    ix, iy = cx.long(), cy.long()  # floor: both are >= 0
    size_l, size_w = boxes[..., 3] / cell_x, boxes[..., 4] / cell_y
    radius = gaussian_radius(size_l, size_w, gaussian_overlap).long().clamp(min=min_radius)
    radius = torch.where(mask, radius, torch.zeros_like(radius))

    heatmap = torch.zeros((b, num_classes, h * w), device=device)
    if mask.any():
        r_max = int(radius.max())
        u = torch.arange(-r_max, r_max + 1, device=device)
        du, dv = u.view(1, -1), u.view(-1, 1)  # (1, D) along x, (D, 1) along y
        bi, oi = mask.nonzero(as_tuple=True)
        r = radius[bi, oi][:, None, None]
        sigma = (2 * r + 1).double() / 6
        value = torch.exp(-(du * du + dv * dv).double()[None] / (2 * sigma * sigma))
        value = torch.where(value < torch.finfo(torch.float64).eps, 0.0, value).float()
        x, y = ix[bi, oi][:, None, None] + du, iy[bi, oi][:, None, None] + dv
        inside = (du.abs() <= r) & (dv.abs() <= r) & (x >= 0) & (x < w) & (y >= 0) & (y < h)
        cls = boxes[bi, oi, 7].long() - 1
        flat = (bi * num_classes + cls)[:, None, None] * (h * w) + y * w + x
        heatmap.view(-1).scatter_reduce_(0, flat[inside], value.expand_as(flat)[inside], reduce="amax")
    codes = torch.stack([cx - ix, cy - iy, boxes[..., 2], *boxes[..., 3:6].clamp(min=1e-5).log().unbind(-1),
                         torch.cos(boxes[..., 6]), torch.sin(boxes[..., 6])], dim=-1)
    codes = codes * mask[..., None]
    return CenterTargets(heatmap=heatmap.view(b, num_classes, h, w), index=(iy * w + ix) * mask, mask=mask,
                         codes=codes, boxes=boxes[..., :7])
