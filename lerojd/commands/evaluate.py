"""`lerojd evaluate`: KITTI/VoD 3D and BEV AP per region of a folder of prediction files.

Frames are the prediction files (`<5 digits>.txt`, 16 columns, the score last), or the image set
given by --frames; each needs a ground-truth file in --gt-dir (a prediction without one is an error).
A frame of the --frames set without a prediction file counts as no detections (said once on stderr).
The metrics JSON {region: {class: {"3d": AP, "bev": AP}, "mAP": {...}}} (percent) is written atomically.

`--handoff DIR` (a training's `lerojd train --handoff DIR`) copies the metrics that training computed for
these very prediction files when its key is this call's (lerojd.training.handoff), without loading the evaluator.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lerojd.runtime import runlock
from lerojd.training import handoff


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
    parser.add_argument("--handoff", type=Path,
                        help="folder of a training's --handoff: take its metrics when they are this call's")


def main(args: argparse.Namespace) -> None:
    with runlock.hold(runlock.run_folder(args.out), "lerojd evaluate"):  # one writer per run folder
        evaluate_or_take_over(args)


def evaluate_or_take_over(args: argparse.Namespace) -> None:
    if args.handoff is not None:
        key = handoff.evaluate_key(pred_dir=args.pred_dir, gt_dir=args.gt_dir, frames_file=args.frames,
                                   regions_file=args.regions_file, recall_points=args.recall_points, iou=args.iou)
        why_not = handoff.take(args.handoff, handoff.METRICS, key, args.out)
        if why_not is None:
            print(f"evaluate: the metrics of {args.handoff} (these prediction files, same ground truth, options "
                  f"and code) copied to {args.out}")
            print_metrics(json.loads(Path(args.out).read_text()))
            return
        print(f"lerojd evaluate: not taken over from {args.handoff}: {why_not}; evaluating", file=sys.stderr)
    from lerojd.evaluation.folder import (
        evaluate_folder,  # here: a hand-over needs no evaluator (torch, ~1.5 s to import)
    )

    print_metrics(evaluate_folder(gt_dir=args.gt_dir, pred_dir=args.pred_dir, out=args.out,
                                  regions_file=args.regions_file, recall_points=args.recall_points, iou=args.iou,
                                  frames_file=args.frames))


def print_metrics(metrics: dict) -> None:
    for region, per_class in metrics.items():
        cells = "  ".join(f"{cls} {v['3d']:.2f}/{v['bev']:.2f}" for cls, v in per_class.items())
        print(f"{region:>10}  3D/BEV AP  {cells}")
