"""`lerojd link-vod`: check that a directory has the VoD layout, then link it into the results tree."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from lerojd.data.vod import VodLayout, check_layout


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vod-root", type=Path, required=True, help="path to view_of_delft_PUBLIC")
    parser.add_argument("--out", type=Path, required=True, help="symlink to create (e.g. results/data/vod)")


def main(args: argparse.Namespace) -> None:
    root = args.vod_root.resolve()
    check_layout(root)
    VodLayout(root)  # validates the radar folder choice as the rest of the pipeline will
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_name(f".{args.out.name}.tmp-link")
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    os.symlink(root, tmp, target_is_directory=True)
    os.replace(tmp, args.out)
    print(f"link-vod: {args.out} -> {root}")
