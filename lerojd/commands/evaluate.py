"""`lerojd evaluate`: KITTI/VoD 3D and BEV AP per region of a folder of prediction files.

Frames are the prediction files (`<5 digits>.txt`, 16 columns, the score last), or the image set
given by --frames; each needs a ground-truth file in --gt-dir (a prediction without one is an error).
A frame of the --frames set without a prediction file counts as no detections (said once on stderr).
The metrics JSON {region: {class: {"3d": AP, "bev": AP}, "mAP": {...}}} (percent) is written atomically.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lerojd.data.vod import read_frame_ids, read_labels
from lerojd.errors import DataError
from lerojd.evaluate import DEFAULT_REGIONS, evaluate, load_regions_file
from lerojd.io import verify_folder_manifest, write_json
from lerojd.predictions import frame_files, read_prediction_file


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--gt-dir", type=Path, required=True, help="ground-truth KITTI label folder")
    parser.add_argument("--pred-dir", type=Path, required=True, help="prediction files (16th column: score)")
    parser.add_argument("--out", type=Path, required=True, help="metrics JSON to write")
    parser.add_argument("--regions-file", type=Path,
                        help="YAML/JSON regions mapping (or under regions: / evaluation.regions); "
                             "default entire, corridor, sr, mr")
    parser.add_argument("--recall-points", type=int, choices=(11, 40), default=11,
                        help="AP over 11 (VoD, default) or 40 recall points")
    parser.add_argument("--iou", default="vod",
                        help="vod (0.5/0.25/0.25, default), kitti (0.7/0.5/0.5) or Car=..,Pedestrian=..,Cyclist=..")
    parser.add_argument("--frames", type=Path,
                        help="image set of the frames to evaluate (default: the prediction files)")


def load_frames(gt_dir: Path, pred_dir: Path, frames_file: Path | None = None):
    """(frames, ground truth, predictions, frames without a prediction file) of a CLI call."""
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


def run(*, gt_dir: Path, pred_dir: Path, out: Path, regions_file: Path | None = None, recall_points: int = 11,
        iou: str = "vod", frames_file: Path | None = None) -> dict:
    """Evaluate and write `out`; returns the metrics."""
    regions = load_regions_file(regions_file) if regions_file is not None else DEFAULT_REGIONS
    frames, gt, predictions, no_prediction = load_frames(gt_dir, pred_dir, frames_file)
    if not frames:
        raise DataError(f"{pred_dir}: no frames to evaluate (no <frame>.txt prediction files)")
    if no_prediction:
        print(f"lerojd evaluate: {len(no_prediction)} of {len(frames)} frames have no prediction file in "
              f"{pred_dir} (first: {no_prediction[0]}); counted as no detections", file=sys.stderr)
    metrics = evaluate(gt, predictions, regions=regions, recall_points=recall_points, iou=iou, frames=frames)
    write_json(out, metrics)
    return metrics


def main(args: argparse.Namespace) -> None:
    metrics = run(gt_dir=args.gt_dir, pred_dir=args.pred_dir, out=args.out, regions_file=args.regions_file,
                  recall_points=args.recall_points, iou=args.iou, frames_file=args.frames)
    for region, per_class in metrics.items():
        cells = "  ".join(f"{cls} {v['3d']:.2f}/{v['bev']:.2f}" for cls, v in per_class.items())
        print(f"{region:>10}  3D/BEV AP  {cells}")
