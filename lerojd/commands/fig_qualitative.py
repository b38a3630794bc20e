"""`lerojd fig-qualitative`: ground truth and detections of radar-only models on radar points (BEV), for
a few test frames (default: the busiest test frame of each half of the test list)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data.boxes import label_boxes_in_radar
from lerojd.data.predictions import read_prediction_dir
from lerojd.data.vod import DETECTION_CLASSES, VodLayout, read_frame_ids, read_labels, read_radar
from lerojd.errors import ConfigError, DataError
from lerojd.report.aggregate import load_manifest
from lerojd.report.fig_qualitative import render_detections
from lerojd.study.notation import notation

BUSIEST = "busiest"  # --frame busiest: the default choice, a word no frame id can be (the report shows it)

def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--frames", "--test", type=Path, required=True, dest="frames",
                        help="image set (the test split) the frames are chosen from")
    parser.add_argument("--experiments", "--manifest", type=Path, required=True, dest="experiments",
                        help="the experiment manifest, results/experiments.json (model names)")
    parser.add_argument("--models", nargs="+", required=True, metavar="EXPERIMENT=PRED_DIR",
                        help="experiment id and its test prediction folder, one per column")
    parser.add_argument("--frame", nargs="*", default=[], dest="frame",
                        help="frame ids to show; 'busiest' or none: the busiest test frame of each half of --frames")
    parser.add_argument("--score-threshold", type=float, default=0.3, help="detections drawn from this score up")
    parser.add_argument("--out-png", type=Path, required=True, help="the figure as PNG")
    parser.add_argument("--out-pdf", type=Path, required=True, help="the figure as PDF")


def busiest_frames(layout: VodLayout, frames: list[str], n: int = 2) -> list[str]:
    """The frame with the most Car / Pedestrian / Cyclist labels in each of n contiguous parts of the test
    list (so that the frames come from different stretches of driving; ties: the earlier frame)."""
    counts = [int(np.isin(read_labels(layout.label(f)).name, DETECTION_CLASSES).sum()) for f in frames]
    parts = np.array_split(np.arange(len(frames)), min(n, len(frames)))
    return [frames[int(max(part, key=lambda i: (counts[i], -i)))] for part in parts if len(part)]


def main(args: argparse.Namespace) -> None:
    models = []
    for item in args.models:
        name, sep, folder = item.partition("=")
        if not sep:
            raise ConfigError(f"--models expects EXPERIMENT=PRED_DIR, got {item!r}")
        models.append((name, Path(folder)))
    layout = VodLayout(args.data_root, radar_scans=5)
    test = read_frame_ids(args.frames)
    frames = [f for f in args.frame if f != BUSIEST] or busiest_frames(layout, test)
    for frame in frames:
        if frame not in test:
            raise DataError(f"{args.frames}: frame {frame} is not a test frame")
    predictions = [read_prediction_dir(folder, frames) for _, folder in models]
    panels = []
    for frame in frames:
        calib = layout.calib(frame)
        labels = read_labels(layout.label(frame))
        keep = np.isin(labels.name, DETECTION_CLASSES)
        gt = label_boxes_in_radar(labels.select(keep), calib)
        radar = read_radar(layout.radar_bin(frame))[:, :3]
        row = []
        for pred in predictions:
            det = pred.get(frame)
            if det is None or len(det) == 0:
                boxes, names = np.zeros((0, 7)), []
            else:
                det = det.select(np.asarray(det.score) >= args.score_threshold)
                boxes = label_boxes_in_radar(det, calib)
                names = list(det.name)
            row.append({"radar": radar, "gt": gt, "gt_names": list(labels.select(keep).name), "boxes": boxes,
                        "names": names})
        panels.append(row)
    by_id = {e["id"]: e for e in load_manifest(args.experiments)["experiments"]}
    missing = [n for n, _ in models if n not in by_id]
    if missing:
        raise ConfigError(f"{args.experiments}: no experiment {missing[0]!r}")
    titles = [notation(by_id[n]["chain"], by_id[n]["method"], "mathtext") for n, _ in models]
    render_detections(panels, [f"frame {f}" for f in frames], titles,
                      args.out_png, args.out_pdf)
    print(f"fig-qualitative: frames {', '.join(frames)} x {len(models)} models -> {args.out_png}")
