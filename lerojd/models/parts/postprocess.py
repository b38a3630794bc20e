"""Decoding and class-agnostic rotated NMS (OpenPCDet post_processing; docs/pointpillars.md, section 3).

Per frame: score = max sigmoid over classes, label = argmax; keep score >= `score_thresh`; top-k
`nms_pre_max`; greedy NMS with the exact rotated BEV IoU (`lerojd.ops.rotated_iou.rotated_iou_bev`,
z ignored), a box is suppressed if its IoU with a kept, higher-scoring box is > `nms_thresh`; keep at
most `nms_post_max`. Axis-aligned NMS at 0.01 would over-suppress side-by-side pedestrians
(docs/pointpillars.md, section 3.2).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import Tensor

from lerojd.models.parts.box_coder import decode_boxes
from lerojd.models.parts.targets import limit_period
from lerojd.ops.rotated_iou import bev_from_sensor_boxes, rotated_iou_bev


def decode_with_direction(box_preds: Tensor, dir_preds: Tensor, anchors: Tensor, dir_offset: float,
                          dir_limit_offset: float, num_dir_bins: int) -> Tensor:
    """box_preds (B, A, 7) encodings, dir_preds (B, A, bins), anchors (A, 7) -> boxes (B, A, 7), radar frame.

    The yaw is folded into one direction period and the direction bin picks the half-turn:
    yaw = limit_period(yaw - offset, limit_offset, period) + offset + period * argmax(dir).
    """
    boxes = decode_boxes(box_preds, anchors[None])
    period = 2 * math.pi / num_dir_bins
    dir_labels = dir_preds.argmax(dim=-1).to(boxes.dtype)
    yaw = limit_period(boxes[..., 6] - dir_offset, dir_limit_offset, period) + dir_offset + period * dir_labels
    return torch.cat([boxes[..., :6], yaw[..., None]], dim=-1)


def rotated_nms(boxes: Tensor, scores: Tensor, iou_thresh: float, max_keep: int | None = None) -> Tensor:
    """Greedy NMS with the exact rotated BEV IoU.

    boxes (N, 7) (x, y, z, l, w, h, yaw), sensor frame, yaw counter-clockwise; scores (N,) ->
    indices (K,) int64 of the kept boxes, highest score first (ties: lower index first). The (N, N)
    IoU matrix is computed once (`rotated_iou_bev` in its robust mode, which gives identical boxes IoU 1
    and skips pairs whose circumscribed circles are apart); the greedy pass walks it in score order and
    drops every box whose IoU with a kept box is > `iou_thresh`.
    """
    order = torch.sort(scores, descending=True, stable=True).indices
    n = order.numel()
    if n == 0:
        return order
    bev = bev_from_sensor_boxes(boxes[order].float())
    over = (rotated_iou_bev(bev, bev, robust=True) > iou_thresh).cpu().numpy()
    keep = greedy_keep(over, n if max_keep is None else max_keep)
    return order[torch.tensor(keep, dtype=torch.long, device=order.device)]


def greedy_keep(suppresses, max_keep: int) -> list[int]:
    """The greedy pass of NMS over boxes in score order: box k is kept unless a kept box suppressed it, and
    then suppresses `suppresses[k]` (a boolean row over all boxes, or the indices of the boxes it overlaps);
    at most `max_keep` boxes. -> kept positions, in order."""
    removed = np.zeros(len(suppresses), dtype=bool)
    keep: list[int] = []
    for k in range(len(suppresses)):
        if removed[k]:
            continue
        keep.append(k)
        if len(keep) >= max_keep:
            break
        removed[suppresses[k]] = True
    return keep


def select_detections(boxes: Tensor, cls_logits: Tensor, score_thresh: float, nms_pre_max: int,
                      nms_thresh: float, nms_post_max: int) -> dict[str, Tensor]:
    """One frame: boxes (A, 7) decoded, cls_logits (A, K) ->
    {"boxes": (D, 7) float32 radar frame, "scores": (D,) float32, "labels": (D,) int64 in 0..K-1}."""
    scores, labels = torch.sigmoid(cls_logits).max(dim=-1)
    mask = scores >= score_thresh
    boxes, scores, labels = boxes[mask], scores[mask], labels[mask]
    top = torch.topk(scores, k=min(nms_pre_max, scores.numel())).indices
    keep = top[rotated_nms(boxes[top], scores[top], nms_thresh, max_keep=nms_post_max)]
    return {"boxes": boxes[keep].float(), "scores": scores[keep].float(), "labels": labels[keep].long()}
