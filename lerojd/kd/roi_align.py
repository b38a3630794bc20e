"""Rotated RoI align on a BEV feature map, in pure torch (feature-KD's psi; paper supplementary eq. A3).

Geometry. A BEV map (B, C, H, W) of the detector covers the point-cloud range exactly: rows run along
radar y, columns along radar x, and cell (r, c) spans x in [xmin + c * sx, xmin + (c + 1) * sx] with
sx = (xmax - xmin) / W (likewise y with H), so its centre sits at pixel coordinate (c, r) where
    px = (x - xmin) / sx - 0.5,   py = (y - ymin) / sy - 0.5.
That is `grid_sample`'s `align_corners=False` convention with the normalised coordinates
u = 2 (x - xmin) / (xmax - xmin) - 1 and v likewise.

Sampling. Each box (x, y, z, l, w, h, yaw), radar frame, yaw counter-clockwise from x, gets a G x G grid
of sample points at the centres of G x G equal bins of its BEV rectangle: bin (i, j) lies at
((j + 0.5) / G - 0.5) l along the heading and ((i + 0.5) / G - 0.5) w across it (to the box's left).
Every sample is one bilinear interpolation of the four surrounding cell centres, where cells outside the
map count as zero (grid_sample `padding_mode="zeros"`); one sample per bin.

The release's feature-KD pool (SparseKD's RotatedGridPool) also takes one sample per bin, but not at these
points: it normalises its affine grid by (W - 1) and (H - 1) and samples it with `align_corners=False`, so
its samples lie x' / (W - 1) cells beyond the true ones (x' the cell coordinate: up to one cell, 0.32 m at
paper scale, towards the far edges) and its boxes are stretched by W / (W - 1). This module does not
repeat that; on boxes stretched by W / (W - 1) it gives the release's samples (docs/deviations.md,
section 1.10).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor


def box_sample_points(boxes: Tensor, grid: int) -> Tensor:
    """Radar-frame boxes (N, >= 7) -> sample points (N, G, G, 2) (x, y) in m; [n, i, j] is bin (i, j)."""
    steps = (torch.arange(grid, device=boxes.device, dtype=boxes.dtype) + 0.5) / grid - 0.5
    along = steps.view(1, 1, grid) * boxes[:, 3].view(-1, 1, 1)  # (N, 1, G): j runs along the heading
    across = steps.view(1, grid, 1) * boxes[:, 4].view(-1, 1, 1)  # (N, G, 1): i runs across it
    c, s = torch.cos(boxes[:, 6]).view(-1, 1, 1), torch.sin(boxes[:, 6]).view(-1, 1, 1)
    x = boxes[:, 0].view(-1, 1, 1) + c * along - s * across
    y = boxes[:, 1].view(-1, 1, 1) + s * along + c * across
    return torch.stack([x, y], dim=-1)


def rotated_roi_align(features: Tensor, boxes: Tensor, batch_index: Tensor,
                      point_cloud_range: tuple[float, ...], grid: int = 7) -> Tensor:
    """Bilinearly sampled features of rotated BEV boxes.

    Args:
        features: (B, C, H, W) BEV map covering `point_cloud_range` (module docstring).
        boxes: (N, >= 7) boxes (x, y, z, l, w, h, yaw), radar frame, m and rad; z and h are not used.
        batch_index: (N,) int64 sample of each box in 0..B-1.
        point_cloud_range: (xmin, ymin, zmin, xmax, ymax, zmax) in m.
        grid: G, samples per box side.
    Returns:
        (N, C, G, G) in the features' dtype; [n, :, i, j] is bin (i, j) of box n (`box_sample_points`).
        Differentiable with respect to `features`.
    """
    n, c = boxes.shape[0], features.shape[1]
    out = features.new_zeros((n, c, grid, grid))
    if n == 0:
        return out
    xmin, ymin, _, xmax, ymax, _ = (float(v) for v in point_cloud_range)
    pts = box_sample_points(boxes.to(features.dtype), grid)
    uv = torch.stack([2 * (pts[..., 0] - xmin) / (xmax - xmin) - 1,
                      2 * (pts[..., 1] - ymin) / (ymax - ymin) - 1], dim=-1)  # (N, G, G, 2)
    parts = []
    for b in torch.unique(batch_index).tolist():  # one grid_sample per sample: no copy of the map per box
        rows = (batch_index == b).nonzero(as_tuple=True)[0]
        sample_grid = uv[rows].reshape(1, rows.numel() * grid, grid, 2)
        pooled = F.grid_sample(features[b:b + 1], sample_grid, mode="bilinear", padding_mode="zeros",
                               align_corners=False)  # (1, C, n_b * G, G)
        parts.append((rows, pooled[0].reshape(c, rows.numel(), grid, grid).permute(1, 0, 2, 3)))
    return out.index_copy(0, torch.cat([r for r, _ in parts]), torch.cat([p for _, p in parts]))
