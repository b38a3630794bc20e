"""`lerojd thin`: one thinned-lidar dataset, fraction 1/D built from fraction 2/D by one halving step."""

from __future__ import annotations

import argparse
from pathlib import Path

from lerojd.commands import DATA_ROOT_HELP
from lerojd.data import thinout
from lerojd.data.indexsets import IndexSet
from lerojd.data.thinned import ThinParams, build_thinned
from lerojd.errors import ConfigError
from lerojd.io import atomic_path, write_json


def add_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data-root", type=Path, required=True, help=DATA_ROOT_HELP)
    parser.add_argument("--base", type=Path, required=True, help="base index set (lerojd dedup)")
    parser.add_argument("--parent", type=Path, help="index set of fraction 2/D (omit for D = 2)")
    parser.add_argument("--strategy", required=True,
                        help=f"one of {', '.join(thinout.STRATEGIES)}, or one a --plugin file registers")
    parser.add_argument("--plugin", type=Path, nargs="*", action="extend", default=[],
                        help="Python files registering thin-out strategies (lerojd.data.thinout.register)")
    parser.add_argument("--denominator", type=int, required=True, help="D of the fraction 1/D (2, 4, ..., 256)")
    parser.add_argument("--seed", type=int, default=0, help="global thin-out seed (per-frame seeds derive from it)")
    parser.add_argument("--voxel-size", type=float, default=1.0, help="voxel strategy: cube edge in m")
    parser.add_argument("--knn-radar-scans", type=int, choices=(1, 5), default=5,
                        help="knn strategy: radar cloud the lidar is matched to")
    parser.add_argument("--knn-empty-radar", choices=thinout.EMPTY_RADAR_POLICIES, default="random",
                        help="knn strategy: what a frame without radar points does")
    parser.add_argument("--workers", type=int, default=1, help="worker processes")
    parser.add_argument("--out", type=Path, required=True, help="thinned index set (.npz)")
    parser.add_argument("--manifest", type=Path, required=True, help="manifest JSON")


def main(args: argparse.Namespace) -> None:
    for plugin in args.plugin:
        thinout.load_plugin(plugin)
    if args.strategy not in thinout.STRATEGIES:
        raise ConfigError(f"thinout.strategies: unknown strategy {args.strategy!r} "
                          f"(known: {', '.join(thinout.STRATEGIES)})")
    step = thinout.fraction_exponent(f"1/{args.denominator}")
    if step == 0:
        raise ConfigError("thin: fraction 1 is the base set itself; ask for D = 2 or more")
    if (step == 1) != (args.parent is None):
        raise ConfigError("thin: --parent is required for D > 2 and not allowed for D = 2")
    base = IndexSet.load(args.base)
    parent = IndexSet.load(args.parent) if args.parent else None
    params = ThinParams(strategy=args.strategy, step=step, seed=args.seed, voxel_size=args.voxel_size,
                        knn_radar_scans=args.knn_radar_scans, knn_empty_radar=args.knn_empty_radar,
                        plugins=tuple(str(p.resolve()) for p in args.plugin))
    thinned, manifest = build_thinned(args.data_root, base, parent, params, args.workers)
    with atomic_path(args.manifest) as tmp_manifest:
        manifest["parent"] = str(args.parent) if args.parent else "base"
        manifest["sha256"] = thinned.save(args.out)
        write_json(tmp_manifest, manifest)
    t = manifest["totals"]
    print(f"thin {args.strategy} 1/{args.denominator}: {t['before']} -> {t['after']} points")
