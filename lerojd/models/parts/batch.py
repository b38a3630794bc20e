"""Collating frames into one batch of tensors, and moving a batch to a device."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from lerojd.data.features import FEATURES


def collate(samples: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Frames -> batch.

    Each sample: {"points": float32 (N, 9) common layout, radar frame; "gt_boxes": float32 (G, 7)
    (x, y, z, l, w, h, yaw) radar frame; "gt_labels": int64 (G,) class id 0..K-1; "frame": str}.
    Returns {"points": (sum N, 10) float32 with the sample index in column 0,
    "gt_boxes": (B, Gmax, 8) float32 (box, class id + 1; rows of zeros pad), "frames": list[str]}.
    """
    points, boxes = [], []
    for i, s in enumerate(samples):
        p = np.asarray(s["points"], dtype=np.float32).reshape(-1, len(FEATURES))
        points.append(np.concatenate([np.full((len(p), 1), i, dtype=np.float32), p], axis=1))
        b = np.asarray(s["gt_boxes"], dtype=np.float32).reshape(-1, 7)
        lab = np.asarray(s["gt_labels"], dtype=np.int64).reshape(-1)
        if len(lab) != len(b):
            raise ValueError(f"frame {s.get('frame')!r}: {len(b)} boxes but {len(lab)} labels")
        boxes.append(np.concatenate([b, (lab + 1).astype(np.float32)[:, None]], axis=1))
    g_max = max((len(b) for b in boxes), default=0)
    gt = np.zeros((len(samples), g_max, 8), dtype=np.float32)
    for i, b in enumerate(boxes):
        gt[i, : len(b)] = b
    pts = np.concatenate(points, axis=0) if points else np.zeros((0, len(FEATURES) + 1), np.float32)
    return {"points": torch.from_numpy(pts), "gt_boxes": torch.from_numpy(gt),
            "frames": [str(s["frame"]) for s in samples]}


def batch_to(batch: dict[str, Any], device: torch.device | str) -> dict[str, Any]:
    """A copy of `batch` with every tensor on `device` (other values as they are)."""
    return {k: v.to(device, non_blocking=True) if isinstance(v, torch.Tensor) else v for k, v in batch.items()}
