"""`lerojd synth`: generate the embedded mini-VoD in the real VoD layout (lerojd.data.synth)."""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.data.synth import generate
from lerojd.errors import DataError
from lerojd.io import write_json


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, help="root of the tree to write (must not exist)")
    parser.add_argument("--frames", type=int, default=400, help="number of frames")
    parser.add_argument("--seed", type=int, default=0, help="seed; the same seed writes the same bytes")
    parser.add_argument("--summary", type=Path, default=None,
                        help="also write the summary to this JSON file (default: none)")
    parser.add_argument("--workers", type=int, default=1, help="processes simulating sequences in parallel")
    parser.add_argument("--force", action="store_true", help="replace an existing --out tree")


def format_summary(s: dict) -> str:
    classes = ", ".join(f"{k} {v}" for k, v in s["objects_per_class"].items())
    return "\n".join([
        f"synth: {s['frames']} frames in {s['sequences']} sequences (train {s['splits']['train']}, "
        f"val {s['splits']['val']}; ego {', '.join(f'{k} {v}' for k, v in s['ego_modes'].items())})",
        f"  labelled objects: {s['objects_per_frame']} per frame; {classes}",
        f"  lidar points per frame: {s['lidar_points_per_frame']:.0f} ({s['lidar_rows_per_frame']:.0f} rows, "
        "each point twice)",
        f"  radar points per frame: {s['radar_points_per_frame']['1_scan']:.0f} (1 scan), "
        f"{s['radar_points_per_frame']['5_scans']:.0f} (5 scans)",
        f"  {s['bytes'] / 1e6:.1f} MB on disk, {s['seconds']:.1f} s",
    ])


def main(args: argparse.Namespace) -> None:
    try:
        summary = generate(args.out, n_frames=args.frames, seed=args.seed, workers=args.workers,
                           overwrite=args.force)
    except OSError as err:  # a full disk, a read-only folder; generate() leaves no partial tree behind
        raise DataError(f"{args.out}: cannot write ({err.strerror or err})") from err
    print(format_summary(summary))
    if args.summary is not None:
        write_json(args.summary, summary)
