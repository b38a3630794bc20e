"""Training and evaluation samples: L / RL / R point clouds and radar-frame ground truth, as a torch Dataset.

A sample of one frame (docs/conventions.md, sections 1 and 2):
- lidar (L, RL): the raw `.bin` rows kept by the base index set (duplicates removed, range crop), then by
  the thinned index set if one is given (its indices point into the base rows), moved into the radar frame
  with the frame's calibration (`FrameCalib.T_radar_lidar`, full precision; the release rounded it);
- radar (RL, R): `radar_5frames` (or the single scan), already in the radar frame;
- stacked radar first, then lidar, in the common 9-column layout with the explicit `is_radar` flag;
- optionally only points inside the camera field of view (the release's FOV_POINTS_ONLY: True);
- ground truth: the label rows of the three detection classes, as radar-frame boxes (N, 7)
  (x, y, z centre, l, w, h, yaw; metres, radians) and class ids 0..2 (Car, Pedestrian, Cyclist).

For training, `DetectionDataset` then applies OpenPCDet's data-processing order: augmentation (one draw
per sample, also applied to an optional teacher cloud), point-range mask (and, when training, removal of
boxes with no corner inside the range), point shuffle. The draw comes from a generator seeded by
(seed, epoch, sample index), so a sample does not depend on which worker builds it or on what was read
before; together with `epoch_batches` this makes the loader order a pure function of (seed, epoch).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from lerojd.data import augment
from lerojd.data.boxes import box_corners, label_boxes_in_radar
from lerojd.data.calib import fov_mask, transform_points
from lerojd.data.features import AssemblyConfig, lidar_features, modality_sensors, radar_features
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import DETECTION_CLASSES, Labels, VodLayout, read_labels, read_lidar, read_radar
from lerojd.errors import ConfigError, DataError

POINT_COLUMNS = 9  # x y z rcs v_r v_r_comp time intensity is_radar (lerojd/data/features.py)


class FrameAssembler:
    """Reads the files of one frame and builds its point cloud and ground truth (no augmentation).

    `base` is required for the lidar modalities (None keeps every raw row, for data without a base set);
    `thin` (optional) selects rows of the base set.
    """

    def __init__(self, layout: VodLayout, modality: str, base: IndexSet | None = None,
                 thin: IndexSet | None = None,
                 config: AssemblyConfig = AssemblyConfig()):  # noqa: B008 (frozen: one shared default is safe)
        self.use_lidar, self.use_radar = modality_sensors(modality)
        if thin is not None and not self.use_lidar:
            raise ConfigError(f"a thinned lidar index set makes no sense for modality {modality!r}")
        self.layout = VodLayout(layout.root, radar_scans=config.radar_scans)
        self.modality, self.base, self.thin, self.config = modality, base, thin, config

    def lidar_rows(self, frame: str) -> np.ndarray:
        """Lidar rows (N, 4) of the raw `.bin` kept by base (and thin), still in the lidar frame."""
        path = self.layout.lidar_bin(frame)
        raw = read_lidar(path)
        rows = np.arange(len(raw)) if self.base is None else self.base[frame]
        if len(rows) and (rows.min() < 0 or rows.max() >= len(raw)):
            raise DataError(f"{path}: base index set points past the {len(raw)} rows of the cloud")
        if self.thin is not None:
            keep = self.thin[frame]
            if len(keep) and (keep.min() < 0 or keep.max() >= len(rows)):
                raise DataError(f"thinned index set of frame {frame} points past its {len(rows)} base rows")
            rows = rows[keep]
        return raw[rows]

    def points(self, frame: str) -> np.ndarray:
        """The frame's cloud, float32 (N, 9), radar frame, radar rows first."""
        calib = self.layout.calib(frame)
        parts = []
        if self.use_radar:
            parts.append(radar_features(read_radar(self.layout.radar_bin(frame))))
        if self.use_lidar:
            lidar = self.lidar_rows(frame)
            parts.append(lidar_features(transform_points(calib.T_radar_lidar, lidar[:, :3]), lidar[:, 3]))
        cloud = np.concatenate(parts, axis=0)
        if self.config.fov_only:
            cloud = cloud[fov_mask(cloud[:, :3], calib.T_cam_radar, calib.P2)]
        return cloud

    def labels(self, frame: str) -> Labels:
        """The frame's label rows, camera frame, as written (all classes; the evaluator's input)."""
        return read_labels(self.layout.label(frame))

    def ground_truth(self, frame: str) -> tuple[np.ndarray, np.ndarray]:
        """Radar-frame boxes float32 (G, 7) and class ids int64 (G,) of the detection classes."""
        labels = self.labels(frame)
        keep = np.isin(labels.name.astype(str), DETECTION_CLASSES)
        labels = labels.select(keep)
        calib = self.layout.calib(frame)
        boxes = label_boxes_in_radar(labels, calib)
        ids = np.array([DETECTION_CLASSES.index(str(n)) for n in labels.name], dtype=np.int64)
        return boxes, ids


def range_mask_points(points: np.ndarray, point_range) -> np.ndarray:
    """Bool (N,): x and y inside [min, max] inclusive (OpenPCDet's mask_points_by_range; z is left to
    the pillariser)."""
    x0, y0, _, x1, y1, _ = point_range
    return (points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0) & (points[:, 1] <= y1)


def range_mask_boxes(boxes: np.ndarray, point_range) -> np.ndarray:
    """Bool (G,): at least one box corner inside the 3D range (OpenPCDet's min_num_corners = 1)."""
    if len(boxes) == 0:
        return np.zeros(0, dtype=bool)
    lo, hi = np.asarray(point_range[:3]), np.asarray(point_range[3:])
    corners = box_corners(boxes)
    return ((corners >= lo) & (corners <= hi)).all(axis=2).any(axis=1)


def sample_rng(seed: int, epoch: int, index: int) -> np.random.Generator:
    """The generator of one training sample: a pure function of (seed, epoch, index)."""
    return np.random.default_rng([seed, epoch, index])


def epoch_batches(n: int, batch_size: int, seed: int, epoch: int, shuffle: bool = True,
                  drop_last: bool = False) -> list[list[tuple[int, int]]]:
    """The batches of one epoch as lists of (epoch, sample index) keys for `DetectionDataset`.

    The order is a permutation drawn from (seed, epoch) alone, so a resumed run replays it exactly.
    """
    order = np.random.default_rng([seed, epoch, 2**31 - 1]).permutation(n) if shuffle else np.arange(n)
    batches = [order[i:i + batch_size] for i in range(0, n, batch_size)]
    if drop_last and batches and len(batches[-1]) < batch_size:
        batches.pop()
    return [[(epoch, int(i)) for i in b] for b in batches]


class DetectionDataset(torch.utils.data.Dataset):
    """Samples of `frames`: dicts with points (N, 9) float32, gt_boxes (G, 7) float32, gt_labels (G,) int64,
    frame str, aug (the draw applied) and, with a `teacher` assembler, teacher_points (M, 9).

    Keys are a sample index (no augmentation) or an (epoch, index) pair from `epoch_batches`; with
    `augment` set, a pair gets the augmentation and shuffle drawn from `sample_rng(seed, epoch, index)`.
    `cache` keeps the assembled (un-augmented) clouds in memory: right for the mini-VoD, not for VoD.
    """

    def __init__(self, assembler: FrameAssembler, frames: list[str], augment_config=None, seed: int = 0,
                 point_range=None, training: bool = False, teacher: FrameAssembler | None = None,
                 cache: bool = False):
        self.assembler, self.frames = assembler, list(frames)
        self.augment_config, self.seed, self.training = augment_config, seed, training
        self.point_range = None if point_range is None else tuple(float(v) for v in point_range)
        self.teacher, self.cache = teacher, cache
        self._cache: dict[str, dict] = {}

    def __len__(self) -> int:
        return len(self.frames)

    def raw(self, index: int) -> dict:
        """The assembled sample before augmentation, range mask and shuffle."""
        frame = self.frames[index]
        if frame in self._cache:
            return self._cache[frame]
        boxes, labels = self.assembler.ground_truth(frame)
        out = {"frame": frame, "points": self.assembler.points(frame), "gt_boxes": boxes, "gt_labels": labels}
        if self.teacher is not None:
            out["teacher_points"] = self.teacher.points(frame)
        if self.cache:
            self._cache[frame] = out
        return out

    def __getitem__(self, key) -> dict:
        epoch, index = key if isinstance(key, tuple) else (None, int(key))
        raw = self.raw(index)
        clouds = {k: raw[k] for k in ("points", "teacher_points") if k in raw}
        boxes, labels = raw["gt_boxes"], raw["gt_labels"]
        rng = None
        params = augment.IDENTITY
        if self.augment_config is not None and epoch is not None:
            rng = sample_rng(self.seed, epoch, index)
            params = augment.draw(self.augment_config, rng)
            clouds = {k: augment.apply_points(params, v) for k, v in clouds.items()}
            boxes = augment.apply_boxes(params, boxes)
        if self.point_range is not None:
            clouds = {k: v[range_mask_points(v, self.point_range)] for k, v in clouds.items()}
            if self.training:
                keep = range_mask_boxes(boxes, self.point_range)
                boxes, labels = boxes[keep], labels[keep]
        if rng is not None and self.augment_config.shuffle_points:
            clouds = {k: augment.shuffle(v, rng) for k, v in clouds.items()}
        sample = {"frame": raw["frame"], "gt_boxes": np.ascontiguousarray(boxes, dtype=np.float32),
                  "gt_labels": np.ascontiguousarray(labels, dtype=np.int64), "aug": params.as_dict()}
        sample.update({k: np.ascontiguousarray(v, dtype=np.float32) for k, v in clouds.items()})
        return sample


def load_index_set(path: str | Path | None) -> IndexSet | None:
    return None if path is None else IndexSet.load(path)
