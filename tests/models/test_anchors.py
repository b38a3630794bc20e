"""Anchors: count, (y, x, class, rotation) order, linspace edges, heights; bottom heights from GT."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.models import build_detector, load_model_config
from lerojd.models.parts.anchors import anchor_bottom_heights_from_boxes, anchor_class_ids, generate_anchors

YAML = Path(__file__).resolve().parents[2] / "config/models/pointpillars.yaml"
RANGE = (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)
SIZES = torch.tensor([[3.9, 1.6, 1.56], [0.8, 0.6, 1.73], [1.76, 0.6, 1.73]])
BOTTOMS = torch.tensor([-0.7, -0.55, -0.7])
ROTS = torch.tensor([0.0, 1.57])


def test_layout_positions_and_heights():
    a = generate_anchors((4, 5), RANGE, SIZES, BOTTOMS, ROTS)
    assert a.shape == (4, 5, 3, 2, 7)
    flat = a.view(-1, 7)
    assert flat.shape[0] == 4 * 5 * 3 * 2
    # linspace over the range, edges included (not cell centres): step (max - min) / (n - 1)
    torch.testing.assert_close(a[0, :, 0, 0, 0], torch.linspace(0.0, 51.2, 5))
    torch.testing.assert_close(a[:, 0, 0, 0, 1], torch.linspace(-25.6, 25.6, 4))
    # flattened order: rotation fastest, then class, then x, then y
    assert flat[1, 6].item() == pytest.approx(1.57) and flat[0, 6].item() == 0.0
    torch.testing.assert_close(flat[2, 3:6], SIZES[1])
    torch.testing.assert_close(flat[6, 0], a[0, 1, 0, 0, 0])
    torch.testing.assert_close(flat[30, 1], a[1, 0, 0, 0, 1])
    # z = bottom + h / 2
    torch.testing.assert_close(a[0, 0, :, 0, 2], BOTTOMS + SIZES[:, 2] / 2)
    ids = anchor_class_ids((4, 5), 3, 2)
    assert ids[:6].tolist() == [0, 0, 1, 1, 2, 2] and ids.numel() == flat.shape[0]


def test_detector_anchors_match_the_head_layout():
    cfg = load_model_config(YAML, "paper")
    model = build_detector(cfg)
    h, w = cfg.feature_map_size
    assert model.anchors.shape == (h * w * 6, 7) == (153600, 7)  # VoD: 153,600 anchors
    assert model.head.conv_cls.out_channels == 6 * 3 and model.head.conv_box.out_channels == 6 * 7
    assert torch.equal(model.anchor_classes, anchor_class_ids((h, w), 3, 2))


def test_bottom_heights_are_per_class_medians():
    boxes = np.array([[5, 0, -0.2, 4, 2, 1.0, 0], [5, 0, 0.0, 4, 2, 1.0, 0], [5, 0, 10.0, 4, 2, 1.0, 0],
                      [5, 0, 0.3, 1, 1, 1.8, 0]])
    labels = np.array([0, 0, 0, 1])
    out = anchor_bottom_heights_from_boxes(boxes, labels, 3)
    np.testing.assert_allclose(out[:2], [-0.5, -0.6])
    assert np.isnan(out[2])


def test_config_bottom_heights_match_the_mini_vod_ground_truth(tmp_path):
    # the radar-frame GT statistics the YAML's anchor heights were taken from (its comment says how)
    from lerojd.data.dataset import FrameAssembler
    from lerojd.data.synth import generate
    from lerojd.data.vod import VodLayout, read_frame_ids

    root = tmp_path / "vod"
    generate(root, n_frames=12, seed=1)
    layout = VodLayout(root)
    assembler = FrameAssembler(layout, "R")
    frames = read_frame_ids(root / "lidar/ImageSets/train.txt") + read_frame_ids(root / "lidar/ImageSets/val.txt")
    boxes, labels = zip(*(assembler.ground_truth(f) for f in frames), strict=True)
    measured = anchor_bottom_heights_from_boxes(np.concatenate(boxes), np.concatenate(labels), 3)
    configured = [a.bottom_height for a in load_model_config(YAML, "small").anchors]
    assert np.all(np.abs(measured - configured) < 0.15), (measured, configured)
