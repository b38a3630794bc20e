"""From RPN boxes to RoIs, and the RoI head's targets (docs/voxel_rcnn.md, sections 3 and 5); pure functions.

- `select_proposals`: per frame, the RPN's best class score and its class per anchor, the top
  `pre` boxes, class-agnostic rotated NMS, the first `post` kept (OpenPCDet's proposal_layer: no score
  threshold). `bounded_rotated_nms` is `rotated_nms` computing the exact IoU only where a cheap bound
  says it may exceed the threshold (the paper scale's 9000 boxes a frame make the full matrix costly).
- `sample_rois`: training only. Each proposal's 3D IoU with the ground truth of its own class;
  foreground (IoU >= min(reg_fg, cls_fg)) up to fg_ratio x roi_per_image without replacement, the rest
  background drawn with replacement, hard_bg_ratio of it from the "hard" band [cls_bg_lo, reg_fg)
  and the rest from the "easy" one (< cls_bg_lo) (OpenPCDet's ProposalTargetLayer).
- `roi_targets`: the IoU-guided score target (0 below cls_bg, 1 above cls_fg, linear between), the
  regression mask (IoU > reg_fg) and the GT box in each RoI's canonical frame (centre at the RoI's,
  x along its heading; the heading folded into (-pi/2, pi/2], so the RPN's direction stands).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import Tensor

from lerojd.models.parts.postprocess import greedy_keep
from lerojd.ops.rotated_iou import bev_from_sensor_boxes, rotated_intersection_bev, rotated_iou_bev_aligned
from lerojd.ops.voxel_roi_pool import rotate_z


def boxes_iou3d(a: Tensor, b: Tensor) -> Tensor:
    """3D IoU (N, M) of boxes a (N, 7), b (M, 7) (x, y, z centre, l, w, h, yaw), any sensor frame:
    rotated BEV intersection x z overlap / (vol_a + vol_b - intersection)."""
    if a.shape[0] == 0 or b.shape[0] == 0:
        return a.new_zeros((a.shape[0], b.shape[0]))
    a, b = a.float(), b.float()
    bev = rotated_intersection_bev(bev_from_sensor_boxes(a), bev_from_sensor_boxes(b), robust=True)
    top = torch.minimum((a[:, 2] + a[:, 5] / 2)[:, None], (b[:, 2] + b[:, 5] / 2)[None, :])
    bottom = torch.maximum((a[:, 2] - a[:, 5] / 2)[:, None], (b[:, 2] - b[:, 5] / 2)[None, :])
    inter = bev * (top - bottom).clamp(min=0)
    vol_a, vol_b = a[:, 3:6].prod(dim=1), b[:, 3:6].prod(dim=1)
    return inter / (vol_a[:, None] + vol_b[None, :] - inter).clamp(min=1e-6)


BOUND_CHUNK = 1 << 22  # box pairs per chunk of the overlap bound


def iou_upper_bound(boxes: Tensor, rows: slice) -> Tensor:
    """An upper bound (R, N) of the BEV IoU of boxes[rows] with all boxes (N, 7): the overlap of the
    axis-aligned rectangles around the rotated footprints bounds the true intersection I, and
    I / (A + B - I) grows with I (also capped by the smaller area)."""
    c, s = torch.cos(boxes[:, 6]).abs(), torch.sin(boxes[:, 6]).abs()
    half = torch.stack([boxes[:, 3] * c + boxes[:, 4] * s, boxes[:, 3] * s + boxes[:, 4] * c], dim=1) / 2
    lo, hi = boxes[:, :2] - half, boxes[:, :2] + half
    ext = (torch.minimum(hi[rows, None], hi[None]) - torch.maximum(lo[rows, None], lo[None])).clamp(min=0)
    area = boxes[:, 3] * boxes[:, 4]
    inter = torch.minimum(ext[..., 0] * ext[..., 1], torch.minimum(area[rows, None], area[None]))
    return inter / (area[rows, None] + area[None] - inter).clamp(min=1e-9)


def bounded_rotated_nms(boxes: Tensor, scores: Tensor, iou_thresh: float, max_keep: int) -> Tensor:
    """`lerojd.models.parts.postprocess.rotated_nms` (greedy, exact rotated BEV IoU in its robust mode, ties by
    index) for many boxes: the exact IoU is computed only for the pairs whose `iou_upper_bound` exceeds the
    threshold, which at the proposal thresholds (0.7, 0.8) are a small share of the N^2. boxes (N, 7),
    scores (N,) -> kept indices (K,), highest score first."""
    order = torch.sort(scores, descending=True, stable=True).indices
    n = order.numel()
    if n == 0:
        return order
    b = boxes[order].float()
    step = max(1, BOUND_CHUNK // n)
    pi, pj = [], []
    for s in range(0, n, step):
        i, j = (iou_upper_bound(b, slice(s, min(n, s + step))) > iou_thresh - 1e-4).nonzero(as_tuple=True)
        later = j > i + s  # each pair once, from the higher-scoring box
        pi.append(i[later] + s)
        pj.append(j[later])
    i, j = torch.cat(pi), torch.cat(pj)
    bev = bev_from_sensor_boxes(b)
    over = rotated_iou_bev_aligned(bev[i], bev[j], robust=True) > iou_thresh if i.numel() else i.bool()
    i, j = i[over].cpu().numpy(), j[over].cpu().numpy()
    suppresses = np.split(j, np.searchsorted(i, np.arange(1, n)))  # pairs are ordered by i
    keep = greedy_keep(suppresses, max_keep)
    return order[torch.tensor(keep, dtype=torch.long, device=order.device)]


def select_proposals(boxes: Tensor, cls_logits: Tensor, pre: int, post: int, nms_thresh: float
                     ) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """RPN boxes (B, A, 7) radar frame and class logits (B, A, K) ->
    rois (B, post, 7), scores (B, post) (the best class logit), labels (B, post) int64 0..K-1 and
    valid (B, post) bool (False: padding, zero boxes); per frame in descending score order."""
    b = boxes.shape[0]
    rois = boxes.new_zeros((b, post, 7))
    scores = boxes.new_zeros((b, post))
    labels = torch.zeros((b, post), dtype=torch.long, device=boxes.device)
    valid = torch.zeros((b, post), dtype=torch.bool, device=boxes.device)
    for i in range(b):
        best, cls = cls_logits[i].max(dim=-1)
        top = torch.topk(best, k=min(pre, best.numel())).indices
        keep = top[bounded_rotated_nms(boxes[i, top], best[top], nms_thresh, max_keep=post)]
        n = keep.numel()
        rois[i, :n], scores[i, :n], labels[i, :n], valid[i, :n] = boxes[i, keep], best[keep], cls[keep], True
    return rois, scores, labels, valid


def max_iou_same_class(rois: Tensor, roi_labels: Tensor, gt_boxes: Tensor, gt_labels: Tensor) -> tuple[Tensor, Tensor]:
    """rois (N, 7) of classes roi_labels (N,), GT (G, 7) of classes gt_labels (G,) -> each RoI's best 3D IoU
    with a GT box of its own class (N,) (0 if there is none) and that box's row (N,) (0 if none)."""
    if gt_boxes.shape[0] == 0:
        return rois.new_zeros(rois.shape[0]), torch.zeros_like(roi_labels)
    iou = boxes_iou3d(rois, gt_boxes) * (roi_labels[:, None] == gt_labels[None, :])
    return iou.max(dim=1)


def _draw(pool: Tensor, n: int, generator: torch.Generator | None) -> Tensor:
    """n entries of `pool` drawn uniformly with replacement (on the CPU generator, then moved)."""
    pick = torch.randint(pool.numel(), (n,), generator=generator)
    return pool[pick.to(pool.device)]


def subsample(max_iou: Tensor, roi_per_image: int, fg_ratio: float, reg_fg_thresh: float, cls_fg_thresh: float,
              cls_bg_thresh_lo: float, hard_bg_ratio: float, generator: torch.Generator | None = None) -> Tensor:
    """Rows (roi_per_image,) int64 of the sampled RoIs given their best IoUs (N,), N >= 1 (module docstring).

    Foreground first (a random subset; with no background at all, roi_per_image draws with replacement),
    then background. Random choices use `generator` (torch's default CPU generator if None).
    """
    fg_max = int(round(fg_ratio * roi_per_image))
    fg = (max_iou >= min(reg_fg_thresh, cls_fg_thresh)).nonzero().view(-1)
    easy = (max_iou < cls_bg_thresh_lo).nonzero().view(-1)
    hard = ((max_iou < reg_fg_thresh) & (max_iou >= cls_bg_thresh_lo)).nonzero().view(-1)
    n_bg = easy.numel() + hard.numel()
    if fg.numel() and not n_bg:
        return _draw(fg, roi_per_image, generator)
    n_fg = min(fg_max, fg.numel())
    fg = fg[torch.randperm(fg.numel(), generator=generator)[:n_fg].to(fg.device)]
    n_bg_take = roi_per_image - n_fg
    if hard.numel() and easy.numel():
        n_hard = min(int(n_bg_take * hard_bg_ratio), hard.numel())
        bg = torch.cat([_draw(hard, n_hard, generator), _draw(easy, n_bg_take - n_hard, generator)])
    else:
        bg = _draw(hard if hard.numel() else easy, n_bg_take, generator)
    return torch.cat([fg, bg])


def sample_rois(rois: Tensor, labels: Tensor, valid: Tensor, gt_boxes: Tensor, *, roi_per_image: int,
                fg_ratio: float, reg_fg_thresh: float, cls_fg_thresh: float, cls_bg_thresh_lo: float,
                hard_bg_ratio: float, generator: torch.Generator | None = None) -> tuple[Tensor, Tensor]:
    """Training RoIs of a batch: rois (B, P, 7), labels (B, P), valid (B, P) from `select_proposals`, gt_boxes
    (B, G, 8) (class id + 1 last, zero rows pad) -> sampled rois (B, roi_per_image, 7), their labels
    (B, roi_per_image). Every frame needs at least one valid proposal."""
    out_rois, out_labels = [], []
    for i in range(rois.shape[0]):
        r, lab = rois[i][valid[i]], labels[i][valid[i]]
        if r.shape[0] == 0:
            raise ValueError(f"frame {i} of the batch has no proposal to sample RoIs from")
        gt = gt_boxes[i][gt_boxes[i, :, 7] > 0]
        max_iou, _ = max_iou_same_class(r, lab, gt[:, :7], gt[:, 7].long() - 1)
        rows = subsample(max_iou, roi_per_image, fg_ratio, reg_fg_thresh, cls_fg_thresh, cls_bg_thresh_lo,
                         hard_bg_ratio, generator)
        out_rois.append(r[rows])
        out_labels.append(lab[rows])
    return torch.stack(out_rois), torch.stack(out_labels)


def canonical_targets(rois: Tensor, gt: Tensor) -> Tensor:
    """GT boxes (R, 7) in the canonical frame of their RoIs (R, 7): centre relative to the RoI's, turned by
    -yaw_roi; yaw relative to the RoI's, folded into [-pi/2, pi/2] (a flipped box is the same box)."""
    yaw_roi = rois[:, 6] % (2 * math.pi)
    centre = rotate_z((gt[:, None, 0:3] - rois[:, None, 0:3]), -yaw_roi)[:, 0]
    heading = (gt[:, 6] - yaw_roi) % (2 * math.pi)
    opposite = (heading > math.pi / 2) & (heading < 1.5 * math.pi)
    heading = torch.where(opposite, (heading + math.pi) % (2 * math.pi), heading)
    heading = torch.where(heading > math.pi, heading - 2 * math.pi, heading).clamp(-math.pi / 2, math.pi / 2)
    return torch.cat([centre, gt[:, 3:6], heading[:, None]], dim=1)


def roi_targets(rois: Tensor, roi_labels: Tensor, roi_batch: Tensor, gt_boxes: Tensor, *, reg_fg_thresh: float,
                cls_fg_thresh: float, cls_bg_thresh: float) -> dict[str, Tensor]:
    """Targets of RoIs (R, 7) with classes (R,) in frames roi_batch (R,) against gt_boxes (B, G, 8) ->
    {"iou": (R,) best same-class 3D IoU, "cls": (R,) score target in [0, 1], "reg_mask": (R,) bool,
    "gt": (R, 7) the matched GT box (radar frame), "gt_canonical": (R, 7) it in the RoI's frame}."""
    iou = rois.new_zeros(rois.shape[0])
    gt_of = rois.new_zeros((rois.shape[0], 7))
    for i in range(gt_boxes.shape[0]):
        m = roi_batch == i
        gt = gt_boxes[i][gt_boxes[i, :, 7] > 0]
        if not bool(m.any()) or gt.shape[0] == 0:
            continue
        best, row = max_iou_same_class(rois[m], roi_labels[m], gt[:, :7], gt[:, 7].long() - 1)
        iou[m], gt_of[m] = best, gt[row, :7]
    cls = ((iou - cls_bg_thresh) / (cls_fg_thresh - cls_bg_thresh)).clamp(0.0, 1.0)
    cls = torch.where(iou > cls_fg_thresh, torch.ones_like(cls), cls)
    return {"iou": iou, "cls": cls, "reg_mask": iou > reg_fg_thresh, "gt": gt_of,
            "gt_canonical": canonical_targets(rois, gt_of)}


def box_corners(boxes: Tensor) -> Tensor:
    """boxes (N, 7) -> corners (N, 8, 3), the 4 bottom then the 4 top corners, counter-clockwise yaw."""
    signs = boxes.new_tensor([[1, 1, -1], [1, -1, -1], [-1, -1, -1], [-1, 1, -1],
                              [1, 1, 1], [1, -1, 1], [-1, -1, 1], [-1, 1, 1]]) / 2
    local = signs[None] * boxes[:, None, 3:6]
    return rotate_z(local, boxes[:, 6]) + boxes[:, None, 0:3]


def corner_loss(pred: Tensor, gt: Tensor) -> Tensor:
    """Per box (N,): mean over the 8 corners of smooth-L1 (beta 1) of the corner distance between pred (N, 7)
    and gt (N, 7), the smaller of gt and gt turned by pi (OpenPCDet's get_corner_loss_lidar)."""
    pc = box_corners(pred)
    flipped = torch.cat([gt[:, :6], gt[:, 6:7] + math.pi], dim=1)
    dist = torch.minimum((pc - box_corners(gt)).norm(dim=2), (pc - box_corners(flipped)).norm(dim=2))
    return torch.where(dist < 1.0, 0.5 * dist * dist, dist - 0.5).mean(dim=1)
