"""Overfitting: a few synthetic frames, enough steps, then decode: AP >= 90 and every box recovered.

Shows that targets, losses, decoding and NMS agree (issue 4's quality bar). The frames are made here:
points on the faces of Car / Pedestrian / Cyclist boxes on a flat ground, objects on a jittered
lattice so that no two boxes overlap (class-agnostic NMS at IoU 0.01 would rightly drop one of two
overlapping boxes). AP comes from `lerojd.evaluation.evaluate` (VoD protocol: R11, IoU 0.5 / 0.25 /
0.25); 11 objects per class and frame over 4 frames give 44 per class, enough for R11 to reach 100
(with fewer than 41 ground-truth boxes of a class, the devkit's 41-point sampling caps AP below 100).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.evaluation import evaluate
from lerojd.models import ModelConfig, build_detector, collate, load_model_config
from lerojd.ops.rotated_iou import bev_from_sensor_boxes, rotated_iou_bev
from lerojd.predictions import detections_to_labels

YAML = Path(__file__).resolve().parents[1] / "config/models/pointpillars.yaml"
GROUND = -0.7  # radar-frame ground height (m), near the mini-VoD's
SIZES = {0: (3.9, 1.6, 1.5), 1: (0.6, 0.6, 1.75), 2: (1.8, 0.6, 1.7)}  # (l, w, h) per class id
LATTICE = [(x, y) for x in np.arange(8.0, 47.0, 5.5) for y in np.arange(-22.0, 22.1, 5.5) if abs(y) <= 0.5 * x]
STEPS = 60



# one intra-op thread: on a small, shared CPU two threads are many times slower for these sizes
pytestmark = pytest.mark.usefixtures("one_torch_thread")


def surface_points(box: np.ndarray, density: float, rng: np.random.Generator) -> np.ndarray:
    """Points (n, 3) uniform on the four sides and the top of a radar-frame box, `density` per m^2."""
    x, y, z, l, w, h, yaw = box
    out = []
    for axis, sign, a, b in ((1, 1, l, h), (1, -1, l, h), (0, 1, w, h), (0, -1, w, h), (2, 1, l, w)):
        n = max(int(a * b * density), 4)
        local = rng.uniform(-0.5, 0.5, (n, 3)) * np.array([l, w, h])
        local[:, axis] = sign * np.array([l, w, h])[axis] / 2
        c, s = math.cos(yaw), math.sin(yaw)
        out.append(local @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) + np.array([x, y, z]))
    return np.concatenate(out)


def make_frame(index: int, rng: np.random.Generator) -> dict:
    slots = rng.permutation(len(LATTICE))[:33]
    boxes, labels = [], []
    for k, slot in enumerate(slots):
        cls = k % 3
        x, y = np.asarray(LATTICE[slot]) + rng.uniform(-0.3, 0.3, 2)
        l, w, h = SIZES[cls]
        boxes.append([x, y, GROUND + h / 2, l, w, h, rng.uniform(-math.pi, math.pi)])
        labels.append(cls)
    boxes = np.array(boxes, np.float32)
    objects = np.concatenate([surface_points(b, 12.0, rng) for b in boxes])
    ground = np.column_stack([rng.uniform(0, 51.2, 2000), rng.uniform(-25.6, 25.6, 2000),
                              rng.normal(GROUND, 0.03, 2000)])
    xyz = np.concatenate([objects, ground])
    points = np.zeros((len(xyz), 9), np.float32)
    points[:, :3] = xyz
    points[:, 7] = rng.uniform(0, 1, len(xyz))  # intensity
    return {"points": points, "gt_boxes": boxes, "gt_labels": np.array(labels), "frame": f"{index:05d}"}


def test_overfit_a_few_frames(frame_calib):
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    frames = [make_frame(i, rng) for i in range(4)]
    cfg = load_model_config(YAML, "small")
    # BatchNorm's running statistics must catch up within STEPS steps for the eval-mode decode
    cfg = ModelConfig.from_dict({**cfg.to_dict(), "bn_momentum": 0.1})
    model = build_detector(cfg)
    batch = collate(frames)
    optimizer = torch.optim.AdamW(model.parameters(), lr=3e-3, weight_decay=0.0)
    model.train()
    for _ in range(STEPS):
        loss, parts = model.loss(model(batch), batch)
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        optimizer.step()
    assert parts["cls"] < 0.05 and parts["loc"] < 0.05

    model.eval()
    with torch.no_grad():
        dets = model.decode(model(batch))
    gt = {f["frame"]: detections_to_labels(f["gt_boxes"], np.ones(len(f["gt_boxes"])), f["gt_labels"], frame_calib)
          for f in frames}
    pred = {f["frame"]: detections_to_labels(d["boxes"].numpy(), d["scores"].numpy(), d["labels"].numpy(),
                                             frame_calib) for f, d in zip(frames, dets, strict=True)}
    metrics = evaluate(gt, pred)["entire"]
    assert metrics["mAP"]["3d"] >= 90 and metrics["mAP"]["bev"] >= 90, metrics
    # stricter than the protocol: every box found by a detection of its class with BEV IoU >= 0.5
    for f, d in zip(frames, dets, strict=True):
        iou = rotated_iou_bev(bev_from_sensor_boxes(torch.as_tensor(f["gt_boxes"])),
                              bev_from_sensor_boxes(d["boxes"]), robust=True)
        same = torch.as_tensor(f["gt_labels"])[:, None] == d["labels"][None, :]
        assert bool(((iou * same).max(dim=1).values >= 0.5).all())
