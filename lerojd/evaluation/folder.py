"""KITTI/VoD AP per region (entire, corridor, sr, mr): the public API, implemented in `lerojd.evaluation`.

`evaluate(gt, predictions, regions=DEFAULT_REGIONS, recall_points=11, iou=VOD_IOU, min_height=40.0)`
returns {region: {class: {"3d": AP, "bev": AP}, "mAP": {"3d": .., "bev": ..}}} in percent;
`evaluate_folder` does the same for a folder of prediction files and writes the metrics JSON (`lerojd
evaluate`, and a training's hand-over of its test evaluation, lerojd.training.handoff).
"""

from __future__ import annotations

import sys
from pathlib import Path

from lerojd.data.predictions import frame_files, read_prediction_file
from lerojd.data.vod import read_frame_ids, read_labels
from lerojd.errors import DataError
from lerojd.evaluation import (
    DEFAULT_REGIONS,
    KITTI_IOU,
    VOD_IOU,
    Region,
    evaluate,
    iou_set,
    regions_from_config,
)
from lerojd.evaluation.protocol import load_regions_file
from lerojd.io import verify_folder_manifest, write_json

__all__ = [
    "DEFAULT_REGIONS", "KITTI_IOU", "VOD_IOU", "Region", "evaluate", "evaluate_folder", "iou_set",
    "load_regions_file", "regions_from_config",
]


def load_prediction_folder(gt_dir: Path, pred_dir: Path, frames_file: Path | None = None):
    """(frames, ground truth, predictions, frames without a prediction file) of a folder evaluation."""
    verify_folder_manifest(pred_dir)  # written by lerojd predict: no file changed, missing or added since
    pred_files = frame_files(pred_dir)
    frames = read_frame_ids(frames_file) if frames_file is not None else list(pred_files)
    gt_files = frame_files(gt_dir)
    for frame in frames:
        if frame not in gt_files:
            source = pred_files.get(frame, frames_file)
            raise DataError(f"{source}: frame {frame} has no ground-truth file {Path(gt_dir) / (frame + '.txt')}")
    no_prediction = [f for f in frames if f not in pred_files]
    gt = {f: read_labels(gt_files[f]) for f in frames}
    predictions = {f: read_prediction_file(pred_files[f]) for f in frames if f in pred_files}
    return frames, gt, predictions, no_prediction


def evaluate_folder(*, gt_dir: Path, pred_dir: Path, out: Path, regions_file: Path | None = None,
                    recall_points: int = 11, iou: str = "vod", frames_file: Path | None = None) -> dict:
    """Evaluate a folder of prediction files (the frames of `frames_file`, or its files) against `gt_dir`;
    write the metrics JSON `out` and return the metrics."""
    regions = load_regions_file(regions_file) if regions_file is not None else DEFAULT_REGIONS
    frames, gt, predictions, no_prediction = load_prediction_folder(gt_dir, pred_dir, frames_file)
    if not frames:
        raise DataError(f"{pred_dir}: no frames to evaluate (no <frame>.txt prediction files)")
    if no_prediction:
        print(f"lerojd evaluate: {len(no_prediction)} of {len(frames)} frames have no prediction file in "
              f"{pred_dir} (first: {no_prediction[0]}); counted as no detections", file=sys.stderr)
    metrics = evaluate(gt, predictions, regions=regions, recall_points=recall_points, iou=iou, frames=frames)
    write_json(out, metrics)
    return metrics
