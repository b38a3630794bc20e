"""Rotated NMS hand cases: exact rotated IoU keeps side-by-side pedestrians that axis-aligned NMS drops."""

from __future__ import annotations

import math

import torch

from lerojd.models.parts.losses import direction_targets
from lerojd.models.parts.postprocess import decode_with_direction, rotated_nms, select_detections
from lerojd.models.parts.targets import iou_aligned_2d


def standup(boxes):
    c, s = boxes[:, 6].cos().abs(), boxes[:, 6].sin().abs()
    hx, hy = (c * boxes[:, 3] + s * boxes[:, 4]) / 2, (s * boxes[:, 3] + c * boxes[:, 4]) / 2
    return torch.stack([boxes[:, 0] - hx, boxes[:, 1] - hy, boxes[:, 0] + hx, boxes[:, 1] + hy], dim=1)


def test_side_by_side_pedestrians_both_survive():
    # two pedestrians walking side by side, 0.8 m apart, heading 0.6 rad: footprints do not touch, but
    # their axis-aligned enclosing boxes overlap with IoU ~0.08 > 0.01 (axis-aligned NMS would drop one)
    peds = torch.tensor([[10.0, 0.0, -0.2, 0.8, 0.6, 1.7, 0.6], [10.0, 0.8, -0.2, 0.8, 0.6, 1.7, 0.6]])
    assert iou_aligned_2d(standup(peds[:1]), standup(peds[1:])).item() > 0.05
    keep = rotated_nms(peds, torch.tensor([0.8, 0.9]), 0.01)
    assert keep.tolist() == [1, 0]


def test_overlapping_rotated_boxes_are_suppressed():
    cars = torch.tensor([
        [20.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.3],
        [20.3, 0.2, 0.0, 4.1, 1.7, 1.5, 0.45],  # heavily overlapping, higher score: kept
        [20.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.3 + math.pi],  # the first box with the heading reversed
        [26.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0],  # 6 m ahead: separate
        [20.0, 4.0, 0.0, 3.9, 1.6, 1.5, 1.2],  # beside them, turned: separate
    ])
    scores = torch.tensor([0.7, 0.9, 0.6, 0.5, 0.4])
    keep = rotated_nms(cars, scores, 0.01)
    assert keep.tolist() == [1, 3, 4]
    # identical boxes: the second is suppressed (robust IoU 1, not KITTI's coincident-box failure)
    same = torch.tensor([[5.0, 1.0, 0.0, 1.8, 0.6, 1.7, 0.4]] * 2)
    assert rotated_nms(same, torch.tensor([0.5, 0.6]), 0.01).tolist() == [1]


def test_max_keep_and_empty_input():
    boxes = torch.tensor([[float(x), 0.0, 0.0, 0.8, 0.6, 1.7, 0.0] for x in range(0, 20, 2)])
    scores = torch.linspace(0.1, 1.0, 10)
    assert rotated_nms(boxes, scores, 0.01, max_keep=3).tolist() == [9, 8, 7]
    assert rotated_nms(boxes[:0], scores[:0], 0.01).numel() == 0


def test_select_detections_thresholds_scores_and_labels():
    boxes = torch.tensor([[5.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0], [15.0, 0.0, 0.0, 0.8, 0.6, 1.7, 0.0],
                          [25.0, 0.0, 0.0, 1.8, 0.6, 1.7, 0.0]])
    logits = torch.tensor([[3.0, -5.0, -5.0], [-5.0, 1.0, -5.0], [-5.0, -5.0, -3.0]])  # last: p = 0.047
    out = select_detections(boxes, logits, 0.1, 4096, 0.01, 500)
    assert out["labels"].tolist() == [0, 1] and out["labels"].dtype == torch.int64
    torch.testing.assert_close(out["scores"], torch.sigmoid(torch.tensor([3.0, 1.0])))
    torch.testing.assert_close(out["boxes"], boxes[:2])


def test_decoding_with_the_target_direction_bin_recovers_the_heading():
    # encodings carry the heading only up to a half-turn (sin-difference); the bin restores it
    g = torch.Generator().manual_seed(0)
    n = 200
    anchors = torch.zeros(n, 7)
    anchors[:, 3:6] = 1.0
    anchors[:, 6] = torch.randint(0, 2, (n,), generator=g) * 1.57
    yaw = (torch.rand(n, generator=g) - 0.5) * 4 * math.pi
    deltas = torch.zeros(1, n, 7)
    deltas[0, :, 6] = yaw - anchors[:, 6] + math.pi * torch.randint(0, 2, (n,), generator=g)  # maybe flipped
    bins = direction_targets(anchors, (yaw - anchors[:, 6])[:, None].expand(n, 7), 0.78539, 2)
    dir_logits = torch.nn.functional.one_hot(bins, 2).float()[None] * 5
    out = decode_with_direction(deltas, dir_logits, anchors, 0.78539, 0.0, 2)[0, :, 6]
    torch.testing.assert_close(torch.cos(out), torch.cos(yaw), atol=1e-4, rtol=0)
    torch.testing.assert_close(torch.sin(out), torch.sin(yaw), atol=1e-4, rtol=0)


def test_a_score_equal_to_the_threshold_is_kept():
    # OpenPCDet keeps scores >= SCORE_THRESH; the threshold here is exactly the second box's float32 score
    boxes = torch.tensor([[5.0, 0.0, 0.0, 3.9, 1.6, 1.5, 0.0], [15.0, 0.0, 0.0, 0.8, 0.6, 1.7, 0.0]])
    logits = torch.tensor([[2.0, -9.0, -9.0], [-9.0, -0.5, -9.0]])
    thresh = float(torch.sigmoid(torch.tensor(-0.5)))
    out = select_detections(boxes, logits, thresh, 4096, 0.01, 500)
    assert out["labels"].tolist() == [0, 1]
    assert select_detections(boxes, logits, thresh + 1e-6, 4096, 0.01, 500)["labels"].tolist() == [0]
