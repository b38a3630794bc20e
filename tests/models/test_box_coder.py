"""ResidualCoder: encode and decode are exact inverses; hand values."""

from __future__ import annotations

import math

import torch

from lerojd.models.parts.box_coder import decode_boxes, encode_boxes


def random_boxes(n, g):
    centre = torch.randn(n, 3, generator=g, dtype=torch.float64) * 10
    size = torch.rand(n, 3, generator=g, dtype=torch.float64) * 4 + 0.2
    yaw = (torch.rand(n, 1, generator=g, dtype=torch.float64) - 0.5) * 4 * math.pi
    return torch.cat([centre, size, yaw], dim=1)


def test_round_trip_both_ways():
    g = torch.Generator().manual_seed(0)
    boxes, anchors = random_boxes(1000, g), random_boxes(1000, g)
    torch.testing.assert_close(decode_boxes(encode_boxes(boxes, anchors), anchors), boxes)
    deltas = torch.randn(1000, 7, generator=g, dtype=torch.float64)
    torch.testing.assert_close(encode_boxes(decode_boxes(deltas, anchors), anchors), deltas)


def test_hand_values():
    anchor = torch.tensor([[10.0, 0.0, -0.5, 3.0, 4.0, 2.0, 0.5]])  # diagonal 5
    box = torch.tensor([[13.0, -5.0, 0.5, 6.0, 4.0, 1.0, 0.7]])
    expected = torch.tensor([[0.6, -1.0, 0.5, math.log(2.0), 0.0, math.log(0.5), 0.2]])
    torch.testing.assert_close(encode_boxes(box, anchor), expected)
    assert encode_boxes(anchor, anchor).abs().max() == 0
