"""`evaluate`: KITTI/VoD 3D and BEV AP per region and class, the numbers of the VoD devkit.

The VoD protocol by default (docs/evaluation.md, section 8): one difficulty level (ground
truth with 2D box height > 40 px, every occlusion level, truncation unused), BEV and 3D IoU Car 0.5 /
Pedestrian 0.25 / Cyclist 0.25 with a strict `>`, the 41-point PR curve with KITTI's threshold
sampling, AP over 11 recall points (recall 0 included); mAP is the plain mean over the classes.
The same function serves model selection during training and `lerojd evaluate`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from lerojd.data.vod import DETECTION_CLASSES, Labels
from lerojd.errors import ConfigError, DataError
from lerojd.evaluation.matching import NEIGHBOURS, class_ap, dt_ignore_flags, gt_ignore_flags
from lerojd.evaluation.overlaps import FlatBoxes, PairOverlaps, flatten, pair_overlaps, take_frames, take_pairs
from lerojd.evaluation.protocol import DEFAULT_REGIONS, METRICS, VOD_IOU, Region, iou_set, regions_from_config


def _check_predictions(frame: str, labels: Labels) -> None:
    if len(labels) == 0:
        return
    score = np.asarray(labels.score, dtype=np.float64)
    if not np.all(np.isfinite(score)):
        row = int(np.nonzero(~np.isfinite(score))[0][0])
        raise DataError(f"predictions of frame {frame}: detection {row} has no finite score (16th column)")
    dims = np.asarray(labels.dims_hwl, dtype=np.float64).reshape(-1, 3)
    if not np.all(dims > 0):
        row = int(np.nonzero(~np.all(dims > 0, axis=1))[0][0])
        raise DataError(f"predictions of frame {frame}: detection {row} has a non-positive size {dims[row]}")


def _resolve_regions(regions) -> dict[str, Region]:
    if isinstance(regions, Mapping) and regions and all(isinstance(r, Region) for r in regions.values()):
        return dict(regions)
    return regions_from_config(regions)


@dataclass
class FrameSet:
    """What `evaluate` computes before regions and thresholds come in: the ground truth and detections of
    the evaluated frames as flat arrays, their pair overlaps, and the evaluated classes.

    `take(picks)` is the frame set of the frames `picks` (indices into this set, repeats allowed) in that
    order. It recomputes no overlap: overlaps are per frame, so they equal those `prepare` computes for
    the same frames (the paired bootstrap scores hundreds of resamples of one set this way).
    """

    gt: FlatBoxes
    dt: FlatBoxes
    pairs: PairOverlaps
    classes: tuple[str, ...]

    def take(self, picks: Sequence[int] | np.ndarray) -> FrameSet:
        picks = np.asarray(picks, dtype=np.int64)
        gt, dt = take_frames(self.gt, picks), take_frames(self.dt, picks)
        return FrameSet(gt=gt, dt=dt, pairs=take_pairs(self.pairs, self.gt, self.dt, gt, dt, picks),
                        classes=self.classes)


def prepare(gt: Mapping[str, Labels], predictions: Mapping[str, Labels], frames: Sequence[str] | None = None,
            classes: Sequence[str] = DETECTION_CLASSES, trig: str = "libm", device: str = "cpu") -> FrameSet:
    """Check and flatten the frames' labels and compute their pair overlaps (arguments as `evaluate`)."""
    frames = list(predictions) if frames is None else list(frames)
    missing_gt = [f for f in frames if f not in gt]
    if missing_gt:
        raise DataError(f"frame {missing_gt[0]}: predictions but no ground truth "
                        f"({len(missing_gt)} such frame{'s' * (len(missing_gt) > 1)})")
    empty = Labels()
    dt_frames = [predictions.get(f, empty) for f in frames]
    for frame, labels in zip(frames, dt_frames, strict=True):
        _check_predictions(frame, labels)
    gt_boxes = flatten([gt[f] for f in frames], detections=False)
    dt_boxes = flatten(dt_frames, detections=True)
    # Overlaps once per metric, shared by every region and class (the devkit recomputes them per call).
    # Only boxes of an evaluated or neighbour class take part in matching (all others are -1).
    relevant = np.isin(gt_boxes.name, [n for c in classes for n in (c.lower(), NEIGHBOURS.get(c.lower()))
                                       if n is not None])
    pairs = pair_overlaps(gt_boxes, dt_boxes, trig=trig, device=device, gt_mask=relevant)
    return FrameSet(gt=gt_boxes, dt=dt_boxes, pairs=pairs, classes=tuple(classes))


def _scoring_args(regions, recall_points: int, iou, classes: Sequence[str]) -> tuple[dict[str, Region], dict]:
    """The checked regions and IoU thresholds of a scoring (ConfigError on a bad argument)."""
    if recall_points not in (11, 40):
        raise ConfigError(f"recall_points must be 11 or 40, got {recall_points!r}")
    return _resolve_regions(regions), iou_set(iou, tuple(classes))


def score(frame_set: FrameSet, regions=DEFAULT_REGIONS, recall_points: int = 11, iou=VOD_IOU,
          min_height: float = 40.0, max_occlusion: float = 4) -> dict:
    """AP of a prepared frame set per region and class (arguments and result as `evaluate`)."""
    classes = frame_set.classes
    regions, thresholds = _scoring_args(regions, recall_points, iou, classes)
    gt_boxes, dt_boxes, pairs = frame_set.gt, frame_set.dt, frame_set.pairs
    overlap = {"bev": pairs.bev, "3d": pairs.d3}
    results: dict = {}
    for name, region in regions.items():
        per_class: dict = {}
        for cls in classes:
            gt_flags = gt_ignore_flags(gt_boxes, cls, region, min_height, max_occlusion)
            dt_flags = dt_ignore_flags(dt_boxes, cls, region, min_height)
            per_class[cls] = {
                metric: class_ap(gt_boxes, dt_boxes, pairs.gt, pairs.dt, overlap[metric],
                                 thresholds[cls][metric], gt_flags, dt_flags, recall_points)
                for metric in ("3d", "bev")
            }
        per_class["mAP"] = {metric: _mean([per_class[c][metric] for c in classes]) for metric in ("3d", "bev")}
        results[name] = per_class
    return results


def evaluate(gt: Mapping[str, Labels], predictions: Mapping[str, Labels], regions=DEFAULT_REGIONS,
             recall_points: int = 11, iou=VOD_IOU, min_height: float = 40.0, max_occlusion: float = 4,
             classes: Sequence[str] = DETECTION_CLASSES, frames: Sequence[str] | None = None,
             trig: str = "libm", device: str = "cpu") -> dict:
    """AP in percent: {region: {class: {"3d": AP, "bev": AP}, "mAP": {"3d": .., "bev": ..}}}.

    gt, predictions: frame id -> camera-frame Labels (predictions with scores). The frames evaluated
    are `frames`, by default the keys of `predictions`; a frame without predictions counts as no
    detections, a frame without ground truth is an error. regions: name -> Region, or a config
    mapping (`regions_from_config`); iou: "vod", "kitti", "Car=0.7,..." or a mapping (`iou_set`);
    recall_points: 11 or 40. Ground-truth boxes whose height is <= min_height px or occlusion >
    max_occlusion are ignored, and so are detections lower than min_height px (any class).
    trig="libm" makes every overlap bit-identical to the devkit's (`lerojd.ops.rotated_iou`).
    `prepare` + `score` are its two halves.
    """
    regions, _ = _scoring_args(regions, recall_points, iou, classes)  # before the overlaps: fail at once
    frame_set = prepare(gt, predictions, frames=frames, classes=classes, trig=trig, device=device)
    return score(frame_set, regions=regions, recall_points=recall_points, iou=iou, min_height=min_height,
                 max_occlusion=max_occlusion)


def _mean(values: list[float]) -> float:
    total = 0.0
    for v in values:
        total += v
    return total / len(values) if values else 0.0


__all__ = ["FrameSet", "METRICS", "evaluate", "prepare", "score"]
