"""`lerojd split`: train / val / test frame lists (paper Sec. 4.1) and a record of how they were made."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lerojd.data.split import find_sequences, frames_in_ranges, split_sequences
from lerojd.data.vod import VodLayout, camera_position, read_frame_ids, read_pose, write_frame_ids
from lerojd.errors import ConfigError
from lerojd.io import atomic_path, write_json


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help="VoD root (view_of_delft_PUBLIC layout)")
    parser.add_argument("--method", choices=("sequences", "ranges"), default="sequences",
                        help="sequences: draw whole sequences into val; ranges: the given id ranges")
    parser.add_argument("--val-fraction", type=float, default=0.2, help="share of official training frames in val")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sequence draw")
    parser.add_argument("--max-step", type=float, default=5.0, help="ego movement (m) between frames that starts "
                        "a new sequence")
    parser.add_argument("--train-ranges", default="", help="ranges method: 'first-last,first-last,...'")
    parser.add_argument("--val-ranges", default="", help="ranges method: 'first-last,first-last,...'")
    parser.add_argument("--out-dir", type=Path, required=True, help="writes train.txt, val.txt, test.txt, split.json")


def parse_ranges(text: str, key: str) -> list[list[int]]:
    """'544-1311,1803-2531' -> [[544, 1311], [1803, 2531]]."""
    out = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        first, sep, last = part.partition("-")
        if not sep or not first.isdigit() or not last.isdigit():
            raise ConfigError(f"{key}: expected 'first-last' frame ranges, got {part!r}")
        out.append([int(first), int(last)])
    if not out:
        raise ConfigError(f"{key}: no frame ranges given")
    return out


def ego_positions(layout: VodLayout, frames: list[str]) -> np.ndarray:
    """Camera positions in the odometry frame, (F, 3), from the lidar pose files."""
    positions = [camera_position(read_pose(layout.pose(f)), layout.pose(f)) for f in frames]
    return np.array(positions).reshape(-1, 3)


def main(args: argparse.Namespace) -> None:
    layout = VodLayout(args.data_root)
    official_train = sorted(read_frame_ids(layout.image_set("train")))
    test = sorted(read_frame_ids(layout.image_set("val")))  # the official val becomes our test split
    record: dict = {"method": args.method, "official_train": len(official_train), "test": len(test)}
    if args.method == "sequences":
        sequences = find_sequences(official_train, ego_positions(layout, official_train), args.max_step)
        train, val = split_sequences(sequences, args.val_fraction, args.seed)
        val_set = set(val)
        record.update(seed=args.seed, val_fraction=args.val_fraction, max_step=args.max_step,
                      sequences=[{"first": s[0], "last": s[-1], "frames": len(s),
                                  "split": "val" if s[0] in val_set else "train"} for s in sequences])
    else:
        train = frames_in_ranges(official_train, parse_ranges(args.train_ranges, "split.ranges.train"),
                                 "split.ranges.train")
        val = frames_in_ranges(official_train, parse_ranges(args.val_ranges, "split.ranges.val"), "split.ranges.val")
        if set(train) & set(val):
            raise ConfigError("split.ranges: train and val ranges overlap")
    record.update(train=len(train), val=len(val))
    for name, ids in (("train", train), ("val", val), ("test", test)):
        if not ids:
            raise ConfigError(f"split: the {name} split is empty")
        with atomic_path(args.out_dir / f"{name}.txt") as tmp:
            write_frame_ids(tmp, ids)
    write_json(args.out_dir / "split.json", record)
    print(f"split: train {len(train)}, val {len(val)}, test {len(test)} frames")
