"""Anchor target assignment (OpenPCDet AxisAlignedTargetAssigner; reference/pointpillars_eval_kd.md 1.4).

Anchors of a class are matched only to ground truth of that class, by the axis-aligned 2D IoU of the
"nearest BEV" boxes (each box made axis-aligned, l and w swapped when |yaw| is nearer pi/2 than 0):
- positive if its best IoU >= the class's matched threshold;
- for each GT box, every anchor that ties its best IoU is forced positive (if that IoU > 0),
  with the GT the anchor itself overlaps most;
- background if its best IoU < the unmatched threshold (and not forced positive);
- ignored (-1) in between. No sampling of positives (POS_FRACTION -1).
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from lerojd.models.box_coder import encode_boxes


def limit_period(val: Tensor, offset: float, period: float) -> Tensor:
    """Wrap `val` into [-offset * period, (1 - offset) * period)."""
    return val - torch.floor(val / period + offset) * period


def nearest_bev(boxes: Tensor) -> Tensor:
    """Boxes (N, 7) -> axis-aligned BEV rectangles (N, 4) (x1, y1, x2, y2), l/w swapped if |yaw| >= pi/4."""
    yaw = limit_period(boxes[:, 6], 0.5, math.pi).abs()
    swap = (yaw >= math.pi / 4)[:, None]
    half = torch.where(swap, boxes[:, [4, 3]], boxes[:, [3, 4]]) / 2
    return torch.cat([boxes[:, :2] - half, boxes[:, :2] + half], dim=1)


def iou_aligned_2d(a: Tensor, b: Tensor) -> Tensor:
    """Axis-aligned rectangles a (N, 4), b (M, 4) as (x1, y1, x2, y2) -> IoU (N, M)."""
    ax1, ay1, ax2, ay2 = (v[:, None] for v in a.unbind(dim=1))
    bx1, by1, bx2, by2 = (v[None, :] for v in b.unbind(dim=1))
    iw = (torch.minimum(ax2, bx2) - torch.maximum(ax1, bx1)).clamp_(min=0)
    ih = (torch.minimum(ay2, by2) - torch.maximum(ay1, by1)).clamp_(min=0)
    inter = iw * ih
    union = (ax2 - ax1) * (ay2 - ay1) + (bx2 - bx1) * (by2 - by1) - inter
    return inter / union.clamp_(min=1e-8)


def assign_targets_single(anchors: Tensor, anchor_classes: Tensor, gt_boxes: Tensor, gt_classes: Tensor,
                          matched: Tensor, unmatched: Tensor) -> tuple[Tensor, Tensor]:
    """Targets of one sample.

    Args:
        anchors: (A, 7) anchor boxes, radar frame.
        anchor_classes: (A,) int64 class id 0..K-1 of each anchor.
        gt_boxes: (G, 7) ground-truth boxes, radar frame (padding already removed).
        gt_classes: (G,) int64 class id 0..K-1.
        matched, unmatched: (K,) float IoU thresholds per class.
    Returns:
        labels (A,) int64: -1 ignored, 0 background, 1..K the class id + 1;
        box_targets (A, 7) float: `encode_boxes` of the matched GT for positives, 0 elsewhere.
    """
    n_anchors = anchors.shape[0]
    labels = torch.zeros(n_anchors, dtype=torch.long, device=anchors.device)
    box_targets = anchors.new_zeros((n_anchors, 7))
    if gt_boxes.shape[0] == 0 or n_anchors == 0:
        return labels, box_targets

    # 1. IoU of same-class pairs (other pairs 0, so they can never match or tie a GT's best IoU > 0)
    overlaps = iou_aligned_2d(nearest_bev(anchors), nearest_bev(gt_boxes))
    overlaps = overlaps * (anchor_classes[:, None] == gt_classes[None, :])
    anchor_max, anchor_gt = overlaps.max(dim=1)
    gt_max = overlaps.max(dim=0).values
    gt_max = torch.where(gt_max > 0, gt_max, torch.full_like(gt_max, -1.0))  # a GT with no overlap forces nothing

    # 2. thresholds of each anchor's class
    pos = anchor_max >= matched[anchor_classes]
    neg = anchor_max < unmatched[anchor_classes]
    forced = (overlaps == gt_max[None, :]).any(dim=1)
    fg = pos | forced

    # 3. labels: background, ignore band, positives (forced positives win over background)
    labels = torch.where(neg, labels, torch.full_like(labels, -1))
    labels[fg] = gt_classes[anchor_gt[fg]] + 1
    box_targets[fg] = encode_boxes(gt_boxes[anchor_gt[fg]], anchors[fg])
    return labels, box_targets


def candidate_anchors(anchors: Tensor, grid: tuple[int, int, int], anchor_classes: Tensor, gt_boxes: Tensor,
                      gt_classes: Tensor) -> Tensor:
    """Indices (C,) of the anchors that can overlap a GT box of their class; every other anchor has IoU 0
    with all GT boxes it may match (those of its class).

    anchors (H * W * A, 7) on a regular grid in the (y, x, anchor) order, grid = (H, W, A), anchor_classes
    (H * W * A,), gt_boxes (G, 7), gt_classes (G,). An anchor is a candidate if its centre lies within
    (a GT rectangle of its class + the largest half-extent of that class's anchors) along x and y; this
    avoids the full (H * W * A) x G IoU, the costliest part of assignment on a CPU.
    """
    h, w, a = grid
    dev = anchors.device
    cells = anchors.view(h, w, a, 7)
    xs, ys = cells[0, :, 0, 0].contiguous(), cells[:, 0, 0, 1].contiguous()
    slot_class = anchor_classes[:a]  # the class of each of the A anchors of a location
    rect = nearest_bev(cells[0, 0])
    half = (rect[:, 2:] - rect[:, :2]).max(dim=1).values / 2  # (A,) largest half-extent per anchor slot
    k = int(slot_class.max()) + 1
    reach = torch.stack([half[slot_class == c].max() for c in range(k)]) + 1e-3  # per class, plus a margin
    r = nearest_bev(gt_boxes)
    g_reach = reach[gt_classes]
    jx0 = torch.searchsorted(xs, (r[:, 0] - g_reach).contiguous())
    jx1 = torch.searchsorted(xs, (r[:, 2] + g_reach).contiguous(), right=True)
    jy0 = torch.searchsorted(ys, (r[:, 1] - g_reach).contiguous())
    jy1 = torch.searchsorted(ys, (r[:, 3] + g_reach).contiguous(), right=True)
    col, row = torch.arange(w, device=dev), torch.arange(h, device=dev)
    in_x = (col[None] >= jx0[:, None]) & (col[None] < jx1[:, None])  # (G, W)
    in_y = (row[None] >= jy0[:, None]) & (row[None] < jy1[:, None])  # (G, H)
    near = (in_y[:, :, None] & in_x[:, None, :]).flatten(1)  # (G, H * W)
    per_class = torch.stack([near[gt_classes == c].any(dim=0) for c in range(k)])  # (K, H * W)
    mask = per_class[slot_class].T  # (H * W, A): location near a GT of the slot's class
    return mask.flatten().nonzero(as_tuple=True)[0]


def assign_targets(anchors: Tensor, grid: tuple[int, int, int], anchor_classes: Tensor, gt_boxes: Tensor,
                   matched: Tensor, unmatched: Tensor) -> tuple[Tensor, Tensor]:
    """Batch targets.

    anchors (A_total, 7) on the grid (H, W, A) in (y, x, anchor) order, anchor_classes (A_total,),
    gt_boxes (B, G, 8) (box + class 1..K, 0 = padding), matched / unmatched (K,) ->
    labels (B, A_total) int64 (-1 / 0 / 1..K), box_targets (B, A_total, 7). Same result as
    `assign_targets_single` on all anchors: it runs on the `candidate_anchors` only, the rest are background.
    """
    n = anchors.shape[0]
    labels = torch.zeros((gt_boxes.shape[0], n), dtype=torch.long, device=anchors.device)
    targets = anchors.new_zeros((gt_boxes.shape[0], n, 7))
    for i, sample in enumerate(gt_boxes):
        valid = sample[:, 7] > 0
        boxes, classes = sample[valid, :7], sample[valid, 7].long() - 1
        if boxes.shape[0] == 0:
            continue
        cand = candidate_anchors(anchors, grid, anchor_classes, boxes, classes)
        labels[i, cand], targets[i, cand] = assign_targets_single(anchors[cand], anchor_classes[cand], boxes,
                                                                  classes, matched, unmatched)
    return labels, targets
