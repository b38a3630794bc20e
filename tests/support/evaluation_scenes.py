"""Random KITTI scenes for the evaluator tests and benchmark: ground truth plus noisy detections."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lerojd.data.vod import VOD_CLASSES, Labels, write_labels

# typical h, w, l (m) per evaluated class; the other VoD classes borrow the Cyclist size
SIZES = {"Car": (1.6, 1.8, 4.2), "Pedestrian": (1.7, 0.6, 0.6), "Cyclist": (1.7, 0.7, 1.8)}
MAIN = ("Car", "Pedestrian", "Cyclist")
OTHER = tuple(c for c in VOD_CLASSES if c not in MAIN)
EDGES_Z = (0.0, 25.0, 30.0, 50.0)  # region bounds the scenes put boxes exactly on
EDGES_X = (-4.0, 4.0)


def random_gt(rng: np.random.Generator, n: int) -> Labels:
    """n ground-truth boxes: mostly Car / Pedestrian / Cyclist, some other VoD classes, far and low boxes."""
    names = np.where(rng.random(n) < 0.85, rng.choice(MAIN, n), rng.choice(OTHER, n)).astype(object)
    hwl = np.array([SIZES.get(c, SIZES["Cyclist"]) for c in names]).reshape(-1, 3)
    hwl = hwl * rng.uniform(0.8, 1.2, hwl.shape)
    x = rng.uniform(-8.0, 8.0, n)
    z = rng.uniform(-2.0, 56.0, n)
    edge = rng.random(n) < 0.1  # exactly on a region bound
    z[edge] = rng.choice(EDGES_Z, edge.sum())
    edge_x = rng.random(n) < 0.05
    x[edge_x] = rng.choice(EDGES_X, edge_x.sum())
    loc = np.column_stack([x, rng.uniform(1.0, 2.0, n), z])
    top = rng.integers(300, 700, n).astype(float)  # whole pixels: a height of exactly 40 survives the file
    u = rng.random(n)
    height = np.where(u < 0.15, rng.uniform(10.0, 39.9, n), np.where(u < 0.2, 40.0, rng.uniform(40.5, 250.0, n)))
    height = np.where(u < 0.2, np.round(height), height)
    left = rng.uniform(0.0, 1700.0, n)
    bbox = np.column_stack([left, top, left + rng.uniform(20.0, 200.0, n), top + height])
    return Labels(name=names, truncated=rng.integers(0, 3, n).astype(float), occluded=rng.choice([0, 1, 2, 5], n,
                  p=[0.5, 0.25, 0.2, 0.05]), alpha=rng.uniform(-3, 3, n), bbox=bbox, dims_hwl=hwl, loc=loc,
                  ry=rng.uniform(-np.pi, np.pi, n), score=np.full(n, 1.0))


def noisy_detections(rng: np.random.Generator, gt: Labels, n_false: int, noise: float = 0.1) -> Labels:
    """Detections of `gt`: misses, noisy boxes, duplicates, class confusion, false positives, ties."""
    keep = rng.random(len(gt)) < 0.75
    dup = keep & (rng.random(len(gt)) < 0.2)
    idx = np.concatenate([np.nonzero(keep)[0], np.nonzero(dup)[0]])
    det = gt.select(idx) if len(idx) else Labels()
    k = len(det)
    if k:
        det.loc = det.loc + rng.normal(0.0, noise, det.loc.shape) * [1.0, 0.3, 1.0]
        det.dims_hwl = det.dims_hwl * rng.uniform(0.8, 1.25, det.dims_hwl.shape)
        det.ry = det.ry + rng.normal(0.0, 0.1, k) + np.where(rng.random(k) < 0.1, np.pi, 0.0)
        confuse = rng.random(k) < 0.1
        det.name = np.where(confuse, rng.choice(VOD_CLASSES[:4], k), det.name).astype(object)
        moved = rng.random(k) < 0.8  # the rest keep the ground truth's 2D box (e.g. exactly 40 px high)
        det.bbox = det.bbox + np.round(rng.normal(0.0, 4.0, det.bbox.shape)) * moved[:, None]
    fp = random_gt(rng, n_false)
    fp.name = np.array(rng.choice(VOD_CLASSES[:3], n_false), dtype=object)
    det = _concat(det, fp)
    # true detections tend to score higher; a coarse grid of scores makes ties happen
    det.score = np.round(np.concatenate([rng.uniform(0.2, 1.0, k), rng.uniform(0.0, 0.7, n_false)]), 2)
    det.truncated = np.zeros(len(det))
    det.occluded = np.zeros(len(det), dtype=np.int64)
    return det


def _concat(a: Labels, b: Labels) -> Labels:
    return Labels(**{k: np.concatenate([np.asarray(getattr(a, k)), np.asarray(getattr(b, k))])
                     for k in a.__dict__})


def write_scene(root: Path, seed: int, frames: int, max_gt: int = 10, max_fp: int = 5) -> tuple[Path, Path]:
    """Write `frames` frames of ground truth (15 fields) and detections (16 fields) under root."""
    rng = np.random.default_rng(seed)
    gt_dir, dt_dir = root / "gt", root / "dt"
    for i in range(frames):
        frame = f"{i:05d}"
        empty = rng.random() < 0.1
        gt = random_gt(rng, 0 if empty else int(rng.integers(1, max_gt + 1)))
        dt = noisy_detections(rng, gt, int(rng.integers(0, max_fp + 1)), noise=rng.choice([0.03, 0.1, 0.3]))
        if rng.random() < 0.05:
            dt = Labels()
        write_labels(gt_dir / f"{frame}.txt", gt, with_score=False)
        write_labels(dt_dir / f"{frame}.txt", dt, with_score=True)
    return gt_dir, dt_dir
