"""Anchor generation (OpenPCDet AnchorGenerator, `align_center=False`) and anchor heights from data.

docs/pointpillars.md, section 2.1: anchor centres lie on linspace(min, max, W) of the feature map,
i.e. the range edges are included and anchors are not at cell centres; z = bottom height + h / 2.
Flattened order: (y, x, class, rotation), matching the head's channel layout (A = classes x rotations).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import Tensor


def generate_anchors(feature_map_size: tuple[int, int], point_cloud_range: tuple[float, ...],
                     sizes: Tensor, bottom_heights: Tensor, rotations: Tensor) -> Tensor:
    """Anchors of every feature-map location, radar frame.

    Args:
        feature_map_size: (H, W), rows along y, columns along x.
        point_cloud_range: (xmin, ymin, zmin, xmax, ymax, zmax) in m.
        sizes: (K, 3) anchor (l, w, h) per class in m.
        bottom_heights: (K,) anchor bottom z per class in m.
        rotations: (R,) anchor yaws in rad.
    Returns:
        (H, W, K, R, 7) float32 boxes (x, y, z, l, w, h, yaw); `.view(-1, 7)` gives the (y, x, class, rot) order.
    """
    h, w = feature_map_size
    k, r = sizes.shape[0], rotations.shape[0]
    dev = sizes.device
    xs = torch.linspace(point_cloud_range[0], point_cloud_range[3], w, device=dev, dtype=torch.float32)
    ys = torch.linspace(point_cloud_range[1], point_cloud_range[4], h, device=dev, dtype=torch.float32)
    out = torch.empty((h, w, k, r, 7), dtype=torch.float32, device=dev)
    out[..., 0] = xs.view(1, w, 1, 1)
    out[..., 1] = ys.view(h, 1, 1, 1)
    out[..., 2] = (bottom_heights + sizes[:, 2] / 2).view(1, 1, k, 1).float()
    out[..., 3:6] = sizes.view(1, 1, k, 1, 3).float()
    out[..., 6] = rotations.view(1, 1, 1, r).float()
    return out


def anchor_class_ids(feature_map_size: tuple[int, int], num_classes: int, num_rotations: int,
                     device: torch.device | str = "cpu") -> Tensor:
    """(H * W * K * R,) int64 class id 0..K-1 of each anchor in the flattened (y, x, class, rot) order."""
    h, w = feature_map_size
    ids = torch.arange(num_classes, device=device).view(1, num_classes, 1)
    return ids.expand(h * w, num_classes, num_rotations).reshape(-1)


def register_anchor_buffers(module: torch.nn.Module, cfg: Any) -> None:
    """Give an anchor-head detector its anchors and per-anchor matching constants, derived from `cfg` (an
    AnchorHeadConfig with feature_map_size, point_cloud_range, code_weights): `anchors` (H*W*A, 7),
    `anchor_grid` (H, W, A), `anchor_classes`, `matched` / `unmatched` IoU thresholds per class and
    `code_weights`. Non-persistent buffers: not saved in checkpoints, they move with .to(device); lerojd.kd
    reads them by these names."""
    sizes = torch.tensor([a.size for a in cfg.anchors], dtype=torch.float32)
    bottoms = torch.tensor([a.bottom_height for a in cfg.anchors], dtype=torch.float32)
    rotations = torch.tensor(cfg.anchor_rotations, dtype=torch.float32)
    anchors = generate_anchors(cfg.feature_map_size, cfg.point_cloud_range, sizes, bottoms, rotations)
    module.register_buffer("anchors", anchors.view(-1, 7), persistent=False)
    module.anchor_grid = (*cfg.feature_map_size, cfg.anchors_per_location)
    module.register_buffer("anchor_classes", anchor_class_ids(cfg.feature_map_size, cfg.num_classes,
                                                              len(cfg.anchor_rotations)), persistent=False)
    module.register_buffer("matched", torch.tensor([a.matched_threshold for a in cfg.anchors]), persistent=False)
    module.register_buffer("unmatched", torch.tensor([a.unmatched_threshold for a in cfg.anchors]),
                           persistent=False)
    module.register_buffer("code_weights", torch.tensor(cfg.code_weights), persistent=False)


def anchor_bottom_heights_from_boxes(boxes: np.ndarray, labels: np.ndarray, num_classes: int) -> np.ndarray:
    """Median ground-truth bottom z (z - h / 2, m, in the boxes' frame) per class id 0..K-1.

    boxes (N, 7) (x, y, z centre, l, w, h, yaw); labels (N,) int class ids. Returns (K,) float64,
    NaN for a class without boxes. Used to check the YAML's anchor bottom heights against the radar-frame
    GT statistics (VoD's config copied KITTI's lidar-frame values, docs/pointpillars.md, section 4.2).
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    labels = np.asarray(labels).reshape(-1)
    bottom = boxes[:, 2] - boxes[:, 5] / 2
    return np.array([np.median(bottom[labels == c]) if np.any(labels == c) else np.nan
                     for c in range(num_classes)])
