"""`lerojd fig-thinout`: paper Fig. 2, one frame thinned by each strategy at several fractions (BEV)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data import thinout
from lerojd.data.calib import transform_points
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar
from lerojd.errors import ConfigError
from lerojd.report.fig_thinout import render_thinout_examples
from lerojd.report.figures import FIRST_FRAME, chosen_frame, dataset_name


def parse_thin_arg(text: str) -> tuple[str, int, Path]:
    """'voxel:16:path/indices.npz' -> ('voxel', 16, Path)."""
    parts = text.split(":", 2)
    if len(parts) != 3 or not parts[1].isdigit():
        raise ConfigError(f"--thin expects STRATEGY:DENOMINATOR:PATH, got {text!r}")
    return parts[0], int(parts[1]), Path(parts[2])


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--base", type=Path, required=True, help="base index set")
    parser.add_argument("--thin", action="append", default=[], metavar="STRATEGY:D:PATH",
                        help="a thinned index set to show (repeat); D = 1 needs no file")
    parser.add_argument("--strategies", nargs="+", default=["random", "knn", "voxel"],
                        help="strategies shown, one row each, in this order")
    parser.add_argument("--plugin", type=Path, nargs="*", action="extend", default=[],
                        help="Python files registering thin-out strategies (lerojd.data.thinout.register)")
    parser.add_argument("--frame", help="frame id to show; 'first' or none: the first frame of --frames, else of the "
                        "base set")
    parser.add_argument("--frames", "--test", type=Path, dest="frames",
                        help="image set (the test split) whose first frame is shown without --frame")
    parser.add_argument("--out-png", type=Path, required=True, help="the figure as PNG")
    parser.add_argument("--out-pdf", type=Path, required=True, help="the figure as PDF")


def main(args: argparse.Namespace) -> None:
    for plugin in args.plugin:
        thinout.load_plugin(plugin)
    base = IndexSet.load(args.base)
    given = args.frame not in (None, FIRST_FRAME)
    frame = chosen_frame(args.frame, args.frames) if given or args.frames else base.frames[0]
    layout = VodLayout(args.data_root)
    lidar = read_lidar(layout.lidar_bin(frame))[base[frame], :3]
    radar = transform_points(layout.calib(frame).T_lidar_radar, read_radar(layout.radar_bin(frame))[:, :3])
    kept = {(s, 1): np.arange(len(lidar)) for s in args.strategies}
    for strategy, denominator, path in map(parse_thin_arg, args.thin):
        kept[(strategy, denominator)] = IndexSet.load(path)[frame]
    render_thinout_examples(lidar, radar, kept, args.out_png, args.out_pdf,
                            title=f"{dataset_name(args.data_root)}, frame "
                                  f"{frame}: lidar thinned per strategy (radar in grey; lidar frame)")
