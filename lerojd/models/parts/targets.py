"""Anchor target assignment (OpenPCDet AxisAlignedTargetAssigner; docs/pointpillars.md, section 2.2).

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

from lerojd.models.parts.box_coder import encode_boxes


def limit_period(val: Tensor, offset: float, period: float) -> Tensor:
    """Wrap `val` into [-offset * period, (1 - offset) * period)."""
    return val - torch.floor(val / period + offset) * period


def nearest_bev(boxes: Tensor) -> Tensor:
    """Boxes (N, 7) -> axis-aligned BEV rectangles (N, 4) (x1, y1, x2, y2), l/w swapped if |yaw| >= pi/4."""
    yaw = limit_period(boxes[:, 6], 0.5, math.pi).abs()
    swap = (yaw >= math.pi / 4)[:, None]
    half = torch.where(swap, boxes[:, [4, 3]], boxes[:, [3, 4]]) / 2
    return torch.cat([boxes[:, :2] - half, boxes[:, :2] + half], dim=1)


def iou_rects(a: Tensor, b: Tensor) -> Tensor:
    """IoU of axis-aligned rectangles (..., 4) as (x1, y1, x2, y2), broadcast against each other -> (...)."""
    iw = (torch.minimum(a[..., 2], b[..., 2]) - torch.maximum(a[..., 0], b[..., 0])).clamp(min=0)
    ih = (torch.minimum(a[..., 3], b[..., 3]) - torch.maximum(a[..., 1], b[..., 1])).clamp(min=0)
    inter = iw * ih
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    union = area_a + (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1]) - inter
    return inter / union.clamp(min=1e-8)


def iou_aligned_2d(a: Tensor, b: Tensor) -> Tensor:
    """Axis-aligned rectangles a (N, 4), b (M, 4) as (x1, y1, x2, y2) -> IoU (N, M)."""
    return iou_rects(a[:, None, :], b[None, :, :])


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
                      gt_classes: Tensor, valid: Tensor) -> tuple[Tensor, Tensor]:
    """(frame, anchor) index pairs (C,), (C,) of the anchors that can overlap a GT box of their class in
    their frame; every other anchor has IoU 0 with all GT boxes it may match (those of its class).

    anchors (H * W * A, 7) on a regular grid in the (y, x, anchor) order, grid = (H, W, A), anchor_classes
    (H * W * A,), gt_boxes (B, G, 7), gt_classes (B, G) 0..K-1, valid (B, G) bool (False: padding). An anchor
    is a candidate if its centre lies within (a GT rectangle of its class + the largest half-extent of that
    class's anchors) along x and y. This avoids the full (H * W * A) x G IoU, the costliest part of
    assignment on a CPU, and treats the whole batch in one pass of tensor ops.
    """
    h, w, a = grid
    b, g = gt_classes.shape
    cells = anchors.view(h, w, a, 7)
    xs, ys = cells[0, :, 0, 0].contiguous(), cells[:, 0, 0, 1].contiguous()
    slot_class = anchor_classes[:a]  # the class of each of the A anchors of a location
    rect = nearest_bev(cells[0, 0])
    half = (rect[:, 2:] - rect[:, :2]).max(dim=1).values / 2  # (A,) largest half-extent per anchor slot
    k = int(slot_class.max()) + 1
    reach = torch.stack([half[slot_class == c].max() for c in range(k)]) + 1e-3  # per class, plus a margin
    r = nearest_bev(gt_boxes.reshape(-1, 7))  # (B * G, 4)
    cls = gt_classes.reshape(-1)
    g_reach = reach[cls]
    jx0 = torch.searchsorted(xs, (r[:, 0] - g_reach).contiguous())
    jx1 = torch.searchsorted(xs, (r[:, 2] + g_reach).contiguous(), right=True)
    jy0 = torch.searchsorted(ys, (r[:, 1] - g_reach).contiguous())
    jy1 = torch.searchsorted(ys, (r[:, 3] + g_reach).contiguous(), right=True)
    col, row = torch.arange(w, device=anchors.device), torch.arange(h, device=anchors.device)
    in_x = ((col[None] >= jx0[:, None]) & (col[None] < jx1[:, None])).to(anchors.dtype)  # (B * G, W)
    in_y = ((row[None] >= jy0[:, None]) & (row[None] < jy1[:, None])).to(anchors.dtype)  # (B * G, H)
    # locations near a valid GT box of each (frame, class): a sum over boxes of in_y x in_x outer products,
    # one matmul with the boxes' (frame, class) one-hot folded into in_y
    frame = torch.arange(b, device=anchors.device).repeat_interleave(g)
    group = torch.nn.functional.one_hot(frame * k + cls, b * k).to(anchors.dtype) * valid.reshape(-1, 1)
    near = ((group[:, :, None] * in_y[:, None, :]).reshape(b * g, -1).T @ in_x) > 0  # (B * K * H, W)
    mask = near.view(b, k, h * w)[:, slot_class].transpose(1, 2)  # (B, H * W, A): near a GT of the slot's class
    return mask.reshape(b, -1).nonzero(as_tuple=True)


def assign_targets(anchors: Tensor, grid: tuple[int, int, int], anchor_classes: Tensor, gt_boxes: Tensor,
                   matched: Tensor, unmatched: Tensor) -> tuple[Tensor, Tensor]:
    """Batch targets.

    anchors (A_total, 7) on the grid (H, W, A) in (y, x, anchor) order, anchor_classes (A_total,),
    gt_boxes (B, G, 8) (box + class 1..K, 0 = padding), matched / unmatched (K,) ->
    labels (B, A_total) int64 (-1 / 0 / 1..K), box_targets (B, A_total, 7). Same result as
    `assign_targets_single` per frame on all anchors: the rules run on the `candidate_anchors` of all frames
    at once (each candidate against the GT boxes of its own frame); the rest are background.
    """
    n, (bsz, g) = anchors.shape[0], gt_boxes.shape[:2]
    labels = torch.zeros((bsz, n), dtype=torch.long, device=anchors.device)
    targets = anchors.new_zeros((bsz, n, 7))
    valid = gt_boxes[..., 7] > 0
    if not bool(valid.any()):
        return labels, targets
    boxes, classes = gt_boxes[..., :7], (gt_boxes[..., 7].long() - 1).clamp(min=0)
    fi, ai = candidate_anchors(anchors, grid, anchor_classes, boxes, classes, valid)
    cand, cand_cls = anchors[ai], anchor_classes[ai]

    # 1. IoU of each candidate with the valid same-class GT boxes of its frame (other pairs 0)
    gt_rect = nearest_bev(boxes.reshape(-1, 7)).view(bsz, g, 4)[fi]  # (C, G, 4)
    overlaps = iou_rects(nearest_bev(cand)[:, None, :], gt_rect) * ((cand_cls[:, None] == classes[fi]) & valid[fi])
    anchor_max, anchor_gt = overlaps.max(dim=1)
    gt_max = overlaps.new_zeros((bsz, g)).scatter_reduce(0, fi[:, None].expand(-1, g), overlaps, "amax")
    gt_max = torch.where(gt_max > 0, gt_max, torch.full_like(gt_max, -1.0))  # a GT with no overlap forces nothing

    # 2. thresholds of each anchor's class, 3. labels (forced positives win over background)
    pos = anchor_max >= matched[cand_cls]
    neg = anchor_max < unmatched[cand_cls]
    forced = (overlaps == gt_max[fi]).any(dim=1)
    fg = pos | forced
    cand_labels = torch.where(neg, 0, -1)
    cand_labels[fg] = classes[fi[fg], anchor_gt[fg]] + 1
    labels[fi, ai] = cand_labels
    targets[fi[fg], ai[fg]] = encode_boxes(boxes[fi[fg], anchor_gt[fg]], cand[fg])
    return labels, targets
