"""Sensor statistics of a generated mini-VoD: points per labelled object by class and range, both sensors.

Generates a mini-VoD (or reads an existing tree) and prints, per class and range bin (radar frame, distance
of the box centre), the mean number of radar points (5 scans) and lidar returns inside each labelled box
(grown by 0.3 m, the radar's angular noise), and the share of objects with no radar point at all. This is
what the sensor models of lerojd/data/synth/ are calibrated by (docs/vod.md, section 8).

    .venv/bin/python benchmarks/synth_sensors.py --frames 120
    .venv/bin/python benchmarks/synth_sensors.py --root results/data/vod
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from lerojd.data.boxes import label_boxes_in_radar, points_in_boxes
from lerojd.data.synth import generate
from lerojd.data.vod import VodLayout, read_frame_ids, read_labels, read_lidar, read_radar

CLASSES = ("Car", "Pedestrian", "Cyclist")
BINS = ((0, 10), (10, 20), (20, 30), (30, 40), (40, 50))


def object_counts(root: Path) -> dict:
    """{(class, bin): {"radar": [...], "lidar": [...]}} points per labelled object."""
    layout = VodLayout(root)
    out: dict = defaultdict(lambda: {"radar": [], "lidar": []})
    frames = read_frame_ids(layout.image_set("train")) + read_frame_ids(layout.image_set("val"))
    for frame in frames:
        labels, calib = read_labels(layout.label(frame)), layout.calib(frame)
        radar = read_radar(layout.radar_bin(frame, 5))
        lidar_xyz = read_lidar(layout.lidar_bin(frame))[::2, :3]  # VoD writes every return twice
        lidar_in_radar = (calib.T_radar_lidar[:3, :3] @ lidar_xyz.T).T + calib.T_radar_lidar[:3, 3]
        boxes = label_boxes_in_radar(labels, calib)
        grown = boxes + np.array([0, 0, 0, 0.6, 0.6, 0.6, 0])
        n_radar = points_in_boxes(radar[:, :3], grown).sum(axis=0)
        n_lidar = points_in_boxes(lidar_in_radar, boxes).sum(axis=0)
        dist = np.linalg.norm(boxes[:, :2], axis=1)
        for name, d, nr, nl in zip(labels.name, dist, n_radar, n_lidar, strict=True):
            for lo, hi in BINS:
                if name in CLASSES and lo <= d < hi:
                    out[(name, (lo, hi))]["radar"].append(int(nr))
                    out[(name, (lo, hi))]["lidar"].append(int(nl))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, help="an existing mini-VoD / VoD tree (default: generate one)")
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.root
        if root is None:
            root = Path(tmp) / "vod"
            start = time.perf_counter()
            summary = generate(root, args.frames, args.seed)
            print(f"generated {args.frames} frames in {time.perf_counter() - start:.1f} s, "
                  f"{summary['bytes'] / 1e6:.1f} MB; radar points per frame {summary['radar_points_per_frame']}")
        counts = object_counts(root)
    print(f"{'class':<11}{'range m':>9}{'objects':>9}{'radar pts':>11}{'no radar':>10}{'lidar pts':>11}")
    for name in CLASSES:
        for lo, hi in BINS:
            c = counts.get((name, (lo, hi)))
            if not c:
                continue
            r, li = np.array(c["radar"]), np.array(c["lidar"])
            print(f"{name:<11}{f'{lo}-{hi}':>9}{len(r):>9}{r.mean():>11.1f}{(r == 0).mean():>10.0%}{li.mean():>11.1f}")


if __name__ == "__main__":
    main()
