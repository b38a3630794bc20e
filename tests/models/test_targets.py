"""Target assignment: positives, forced best anchors, the ignore band, classes kept apart."""

from __future__ import annotations

import math

import torch

from lerojd.models.parts.anchors import anchor_class_ids, generate_anchors
from lerojd.models.parts.box_coder import decode_boxes
from lerojd.models.parts.targets import assign_targets, assign_targets_single, iou_aligned_2d, nearest_bev

MATCHED, UNMATCHED = torch.tensor([0.6, 0.5, 0.5]), torch.tensor([0.45, 0.35, 0.35])
SIZES = torch.tensor([[3.9, 1.6, 1.56], [0.8, 0.6, 1.73], [1.76, 0.6, 1.73]])
BOTTOMS = torch.tensor([-0.7, -0.55, -0.7])
RANGE = (0.0, -8.0, -3.0, 16.0, 8.0, 2.0)
GRID = (9, 9, 6)  # anchors every 2 m along x and y


def grid_anchors():
    a = generate_anchors(GRID[:2], RANGE, SIZES, BOTTOMS, torch.tensor([0.0, 1.57])).view(-1, 7)
    return a, anchor_class_ids(GRID[:2], 3, 2)


def index(iy, ix, cls, rot):
    return ((iy * GRID[1] + ix) * 3 + cls) * 2 + rot


def test_nearest_bev_swaps_length_and_width_near_a_right_angle():
    boxes = torch.tensor([[0.0, 0.0, 0, 4.0, 2.0, 1, 0.3], [0.0, 0.0, 0, 4.0, 2.0, 1, 1.2],
                          [0.0, 0.0, 0, 4.0, 2.0, 1, math.pi - 0.2]])
    r = nearest_bev(boxes)
    assert r.tolist()[0] == [-2.0, -1.0, 2.0, 1.0] and r.tolist()[1] == [-1.0, -2.0, 1.0, 2.0]
    assert r.tolist()[2] == [-2.0, -1.0, 2.0, 1.0]
    iou = iou_aligned_2d(torch.tensor([[0.0, 0, 2, 2]]), torch.tensor([[1.0, 0, 3, 2], [5.0, 5, 6, 6]]))
    torch.testing.assert_close(iou, torch.tensor([[1 / 3, 0.0]]))


def test_a_box_on_an_anchor_makes_it_positive_with_a_zero_target():
    anchors, classes = grid_anchors()
    i = index(4, 3, 0, 0)  # car anchor, rotation 0, at x = 6, y = 0
    gt = anchors[i:i + 1].clone()
    labels, targets = assign_targets_single(anchors, classes, gt, torch.tensor([0]), MATCHED, UNMATCHED)
    assert labels[i] == 1 and targets[i].abs().max() < 1e-6
    # the rotated car anchor at the same place has IoU 1.6^2 / (2 * 3.9 * 1.6 - 1.6^2) = 0.26 < 0.45
    assert labels[index(4, 3, 0, 1)] == 0
    # pedestrian and cyclist anchors never match a car
    assert set(labels[classes != 0].tolist()) == {0}
    assert int((labels > 0).sum()) == 1


def test_forced_best_anchor_and_ignore_band():
    anchors, classes = grid_anchors()
    # a pedestrian 0.5 m off the nearest anchor: best IoU 0.18 / 0.78 = 0.23, below even the unmatched
    # threshold 0.35, yet that anchor is forced positive (and gets the exact regression target)
    gt = torch.tensor([[6.5, 0.0, 0.32, 0.8, 0.6, 1.73, 0.0]])
    labels, targets = assign_targets_single(anchors, classes, gt, torch.tensor([1]), MATCHED, UNMATCHED)
    best = index(4, 3, 1, 0)
    assert labels[best] == 2
    torch.testing.assert_close(decode_boxes(targets[best:best + 1], anchors[best:best + 1]), gt)
    assert int((labels > 0).sum()) == 1
    assert int((labels == -1).sum()) == 0
    # a car 0.9 m off one anchor and 1.1 m off the next: IoU 3.0 * 1.6 / (2 * 6.24 - 4.8) = 0.625 -> positive,
    # 2.8 * 1.6 / (2 * 6.24 - 4.48) = 0.56 -> in the ignore band 0.45..0.6
    gt = torch.tensor([[10.9, 4.0, 0.08, 3.9, 1.6, 1.56, 0.0]])
    labels, _ = assign_targets_single(anchors, classes, gt, torch.tensor([0]), MATCHED, UNMATCHED)
    assert labels[index(6, 5, 0, 0)] == 1 and labels[index(6, 6, 0, 0)] == -1
    assert int((labels > 0).sum()) == 1 and int((labels == -1).sum()) == 1
    # a car midway between two anchors (IoU 0.59 with both, below 0.6): both tie for its best, both forced
    gt = torch.tensor([[11.0, 4.0, 0.08, 3.9, 1.6, 1.56, 0.0]])
    labels, _ = assign_targets_single(anchors, classes, gt, torch.tensor([0]), MATCHED, UNMATCHED)
    assert labels[index(6, 5, 0, 0)] == 1 and labels[index(6, 6, 0, 0)] == 1
    assert int((labels > 0).sum()) == 2


def test_batched_assignment_on_candidates_equals_the_full_assignment():
    anchors, classes = grid_anchors()
    g = torch.Generator().manual_seed(0)
    gt = torch.zeros(3, 6, 8)
    gt[:, :, 0] = torch.rand(3, 6, generator=g) * 16
    gt[:, :, 1] = torch.rand(3, 6, generator=g) * 16 - 8
    cls = torch.randint(0, 3, (3, 6), generator=g)
    gt[:, :, 3:6] = SIZES[cls] * (0.8 + 0.4 * torch.rand(3, 6, 1, generator=g))
    gt[:, :, 6] = torch.rand(3, 6, generator=g) * 6.3
    gt[:, :, 7] = cls + 1
    gt[1, 4:] = 0  # padding rows
    gt[2] = 0  # a frame without objects: all background
    labels, targets = assign_targets(anchors, GRID, classes, gt, MATCHED, UNMATCHED)
    for b in range(3):
        valid = gt[b, :, 7] > 0
        ref_l, ref_t = assign_targets_single(anchors, classes, gt[b, valid, :7], gt[b, valid, 7].long() - 1,
                                             MATCHED, UNMATCHED)
        assert torch.equal(labels[b], ref_l)
        torch.testing.assert_close(targets[b], ref_t)
    assert int((labels[0] > 0).sum()) >= 6 and set(labels[2].tolist()) == {0}


def test_batched_assignment_keeps_the_ignore_band_and_the_forced_anchors():
    # the hand cases above, through the batched assignment, in the second frame of a batch
    anchors, classes = grid_anchors()
    gt = torch.zeros(2, 2, 8)
    gt[0, 0] = torch.tensor([2.0, -6.0, 0.32, 0.8, 0.6, 1.73, 0.0, 2])  # a pedestrian on an anchor
    gt[1, 0] = torch.tensor([10.9, 4.0, 0.08, 3.9, 1.6, 1.56, 0.0, 1])  # IoU 0.625 and 0.56 (ignored)
    gt[1, 1] = torch.tensor([6.5, 0.0, 0.32, 0.8, 0.6, 1.73, 0.0, 2])  # best IoU 0.23: forced positive
    labels, targets = assign_targets(anchors, GRID, classes, gt, MATCHED, UNMATCHED)
    assert labels[1, index(6, 5, 0, 0)] == 1 and labels[1, index(6, 6, 0, 0)] == -1
    assert labels[1, index(4, 3, 1, 0)] == 2
    assert int((labels[1] > 0).sum()) == 2 and int((labels[1] == -1).sum()) == 1
    # frame 0: the pedestrian anchor it stands on, and the turned one (IoU 0.36 / 0.6 = 0.6 >= 0.5)
    assert labels[0, index(1, 1, 1, 0)] == labels[0, index(1, 1, 1, 1)] == 2 and int((labels[0] != 0).sum()) == 2
    best = index(4, 3, 1, 0)
    torch.testing.assert_close(decode_boxes(targets[1, best:best + 1], anchors[best:best + 1]), gt[1, 1:2, :7])
