"""`lerojd fig-frame`: one frame of a VoD root in BEV (lidar, radar, label boxes), in the radar frame."""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.data.boxes import label_boxes_in_radar
from lerojd.data.calib import transform_points
from lerojd.data.vod import VodLayout, read_labels, read_lidar, read_radar
from lerojd.errors import LerojdError
from lerojd.report.fig_frame import render_frame
from lerojd.report.figures import chosen_frame, dataset_name


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", "--root", type=Path, required=True, dest="data_root",
                        help="VoD root (lidar/, radar*/ inside)")
    parser.add_argument("--frame", help="5-digit frame id, e.g. 00042; 'first' or none: the first frame of --frames")
    parser.add_argument("--frames", "--test", type=Path, dest="frames",
                        help="image set (the test split) whose first frame is shown without --frame")
    parser.add_argument("--out-png", "--out", type=Path, required=True, dest="out_png", help="the figure as PNG")
    parser.add_argument("--out-pdf", "--pdf", type=Path, default=None, dest="out_pdf",
                        help="also the figure as PDF (default: none)")
    parser.add_argument("--radar-scans", type=int, choices=(1, 5), default=5, help="radar/ (1) or radar_5frames/ (5)")


def main(args: argparse.Namespace) -> None:
    frame = chosen_frame(args.frame, args.frames)
    if not (frame.isdigit() and len(frame) == 5):
        raise LerojdError(f"--frame: expected a 5-digit frame id, got {frame!r}")
    layout = VodLayout(args.data_root, radar_scans=args.radar_scans)
    calib = layout.calib(frame)
    lidar = transform_points(calib.T_radar_lidar, read_lidar(layout.lidar_bin(frame))[:, :3])
    radar = read_radar(layout.radar_bin(frame))
    labels = read_labels(layout.label(frame))
    boxes = label_boxes_in_radar(labels, calib)
    title = (f"{dataset_name(args.data_root)}, frame {frame} (radar frame; {len(labels)} labels, "
             f"{len(radar)} radar points over {args.radar_scans} scan{'s' if args.radar_scans > 1 else ''})")
    render_frame(lidar, radar[:, :3], boxes, labels.name, args.out_png, args.out_pdf, radar_velocity=radar[:, 5],
                 fov_deg=60.0, title=title)
