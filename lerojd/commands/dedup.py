"""`lerojd dedup`: the base lidar cloud of every frame (crop to the radar view, exact duplicates removed).

The crop box is in the radar frame by default (`--crop-frame radar`, default box: the detection range),
or in the lidar frame as the release crops (`--crop-frame lidar`, default box: the release's).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data.dedup import CROP_FRAMES, DEFAULT_CROPS
from lerojd.data.thinned import build_base
from lerojd.data.vod import read_frame_ids
from lerojd.io import atomic_path, write_json


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--split-dir", type=Path, required=True, help="train.txt, val.txt, test.txt: frames to use")
    crop = parser.add_mutually_exclusive_group()
    crop.add_argument("--crop", type=float, nargs=4, metavar=("X_MIN", "Y_MIN", "X_MAX", "Y_MAX"),
                      help="crop box in --crop-frame (default: radar 0 -25.6 51.2 25.6, the detection range; "
                           "lidar 0 -25.6 52.2 25.6, the release's)")
    crop.add_argument("--no-crop", action="store_true", help="keep the whole cloud")
    parser.add_argument("--crop-frame", choices=CROP_FRAMES, default="radar",
                        help="frame of the crop box: radar (default, each frame's calibration) or lidar")
    parser.add_argument("--workers", type=int, default=1, help="worker processes")
    parser.add_argument("--out", type=Path, required=True, help="base index set (.npz)")
    parser.add_argument("--manifest", type=Path, required=True, help="manifest JSON (counts per frame)")


def main(args: argparse.Namespace) -> None:
    frames = sorted({f for name in ("train", "val", "test") for f in read_frame_ids(args.split_dir / f"{name}.txt")})
    crop = None if args.no_crop else (args.crop or list(DEFAULT_CROPS[args.crop_frame]))
    base, manifest = build_base(args.data_root, frames, crop, args.workers, args.crop_frame)
    with atomic_path(args.manifest) as tmp_manifest:
        manifest["sha256"] = base.save(args.out)
        write_json(tmp_manifest, manifest)
    t = manifest["totals"]
    print(f"dedup: {len(frames)} frames, {t['raw']} raw points, {t['cropped_out']} outside the crop, "
          f"{t['duplicates']} duplicates removed, {t['kept']} kept")
