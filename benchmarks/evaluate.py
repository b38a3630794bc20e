"""Evaluator speed: ours (4 regions) vs the VoD devkit (its 2 regions) on the same KITTI files.

    .venv/bin/python benchmarks/evaluate.py [--frames 1296] [--gt 30] [--false-positives 25]

Writes a VoD-val-sized set (1296 frames, ~30 ground-truth boxes and ~50 detections a frame) into a
temporary folder, then times, each from the files: ours = read + `evaluate` (entire, corridor, sr,
mr; 3D and BEV; Car, Pedestrian, Cyclist) and the devkit = `get_label_annotations` + its
`get_official_eval_result` for custom_method 0 and 3 (what `vod.evaluation.Evaluation` runs). Both
are warmed up first on a small set (numba JIT, torch) so that compile time is not counted. Prints
both times, the ratio and the largest AP difference between the two on the shared regions.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repo root, for tests.support.evaluation_scenes

from lerojd.data.predictions import read_prediction_dir  # noqa: E402
from lerojd.data.vod import read_labels, write_labels  # noqa: E402
from lerojd.evaluation.folder import evaluate  # noqa: E402
from tests.support.evaluation_scenes import noisy_detections, random_gt  # noqa: E402

CLASSES = ("Car", "Pedestrian", "Cyclist")


def write_set(root: Path, frames: int, n_gt: int, n_fp: int, seed: int) -> tuple[Path, Path, int, int]:
    rng = np.random.default_rng(seed)
    gt_dir, dt_dir = root / "gt", root / "dt"
    total_gt = total_dt = 0
    for i in range(frames):
        gt = random_gt(rng, int(rng.integers(n_gt - 5, n_gt + 6)))
        dt = noisy_detections(rng, gt, int(rng.integers(n_fp - 5, n_fp + 6)), noise=float(rng.choice([0.05, 0.2])))
        write_labels(gt_dir / f"{i:05d}.txt", gt, with_score=False)
        write_labels(dt_dir / f"{i:05d}.txt", dt, with_score=True)
        total_gt, total_dt = total_gt + len(gt), total_dt + len(dt)
    return gt_dir, dt_dir, total_gt, total_dt


def ours(gt_dir: Path, dt_dir: Path) -> tuple[dict, float]:
    t0 = time.perf_counter()
    preds = read_prediction_dir(dt_dir)
    gt = {f: read_labels(gt_dir / f"{f}.txt") for f in preds}
    t1 = time.perf_counter()
    metrics = evaluate(gt, preds)
    t2 = time.perf_counter()
    return metrics, t1 - t0, t2 - t1


def devkit(gt_dir: Path, dt_dir: Path) -> tuple[dict, float]:
    from vod.evaluation import evaluation_common as common
    from vod.evaluation.kitti_official_evaluate import get_official_eval_result

    t0 = time.perf_counter()
    ids = sorted(p.stem for p in dt_dir.glob("*.txt"))
    dt = common.get_label_annotations(str(dt_dir), ids)
    gt = common.get_label_annotations(str(gt_dir), ids)
    with contextlib.redirect_stdout(io.StringIO()):
        result = get_official_eval_result(gt, dt, [0, 1, 2], custom_method=0)
        result.update(get_official_eval_result(gt, dt, [0, 1, 2], custom_method=3))
    return result, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1296)
    parser.add_argument("--gt", type=int, default=30, help="mean ground-truth boxes a frame")
    parser.add_argument("--false-positives", type=int, default=25, help="mean false positives a frame")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--skip-devkit", action="store_true")
    args = parser.parse_args()
    print(f"cpu cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.2f} (other work slows both sides)")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        warm = root / "warm"
        wg, wd, _, _ = write_set(warm, 8, 10, 5, seed=99)
        ours(wg, wd)
        if not args.skip_devkit:
            devkit(wg, wd)
        gt_dir, dt_dir, n_gt, n_dt = write_set(root / "set", args.frames, args.gt, args.false_positives, args.seed)
        print(f"{args.frames} frames, {n_gt / args.frames:.1f} ground-truth boxes and "
              f"{n_dt / args.frames:.1f} detections a frame")
        metrics, t_read, t_eval = ours(gt_dir, dt_dir)
        t_ours = t_read + t_eval
        print(f"ours   (entire, corridor, sr, mr): {t_ours:8.2f} s  "
              f"(reading {t_read:.2f} s, evaluating {t_eval:.2f} s)")
        if args.skip_devkit:
            return
        ref, t_dev = devkit(gt_dir, dt_dir)
        print(f"devkit (entire, corridor):         {t_dev:8.2f} s")
        print(f"ratio devkit / ours: {t_dev / t_ours:.1f}x")
        worst = max(abs(metrics[region][cls][m] - ref[key][f"{cls}_{m}_all"])
                    for region, key in (("entire", "entire_area"), ("corridor", "roi"))
                    for cls in CLASSES for m in ("3d", "bev"))
        print(f"largest AP difference to the devkit: {worst:.2e} points "
              f"(entire mAP 3D {metrics['entire']['mAP']['3d']:.2f}, corridor {metrics['corridor']['mAP']['3d']:.2f})")


if __name__ == "__main__":
    main()
