"""Forward + backward time of the PointPillars detector per training batch, per scale and thread count.

Times one training step without the optimiser (pillarise, VFE, scatter, backbone, head, target assignment,
loss, backward) on a batch of `--batch` frames, after a warm-up step, and prints the median of `--repeats`
steps and the split between forward, loss and backward. Frames are either mini-VoD frames (`--data-root`,
modality `--modality`, else a 12-frame mini-VoD generated in a temporary directory) or, with `--random N`,
clouds of N lidar points with a 1/r density over the front half-plane (the brief's "~20k points").
Timings on a shared CPU are noisy; the script prints medians.

    .venv/bin/python benchmarks/model_step.py --scale small --threads 1 2
    .venv/bin/python benchmarks/model_step.py --scale small --random 20000
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from lerojd.models import build_detector, collate, load_model_config, model_config_from_dict

REPO = Path(__file__).resolve().parents[1]


def random_frames(n_frames: int, n_points: int, seed: int = 0) -> list[dict]:
    """Lidar-like clouds (density ~ 1/r over x > 0, |azimuth| < 60 deg) and a few boxes per frame."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_frames):
        r, a = rng.uniform(2.0, 50.0, n_points), rng.uniform(-1.0, 1.0, n_points)
        pts = np.zeros((n_points, 9), np.float32)
        pts[:, 0], pts[:, 1] = r * np.cos(a), r * np.sin(a)
        pts[:, 2], pts[:, 7] = rng.uniform(-0.8, 1.0, n_points), rng.uniform(0.0, 1.0, n_points)
        boxes = np.array([[10.0, 2.0, 0.0, 3.9, 1.6, 1.5, 0.1], [15.0, -3.0, 0.1, 0.6, 0.6, 1.7, 1.0],
                          [22.0, 5.0, 0.1, 1.8, 0.6, 1.7, 2.0]], np.float32)
        out.append({"points": pts, "gt_boxes": boxes, "gt_labels": np.array([0, 1, 2]), "frame": f"{i:05d}"})
    return out


def mini_vod_frames(root: Path | None, modality: str, n_frames: int, point_range) -> list[dict]:
    """Training samples (range-masked, no augmentation) of a mini-VoD; a temporary one if `root` is None."""
    from lerojd.data.dataset import DetectionDataset, FrameAssembler
    from lerojd.data.vod import VodLayout

    if root is None:
        from lerojd.data.synth import generate

        with tempfile.TemporaryDirectory(prefix="lerojd_bench_") as tmp:
            generate(Path(tmp) / "vod", n_frames=n_frames, seed=0)
            return mini_vod_frames(Path(tmp) / "vod", modality, n_frames, point_range)
    layout = VodLayout(root)
    frames = sorted(p.stem for p in (layout.root / "lidar/training/label_2").glob("*.txt"))[:n_frames]
    ds = DetectionDataset(FrameAssembler(layout, modality), frames, point_range=point_range, training=True)
    return [ds[i] for i in range(len(ds))]


def time_steps(model, batch, repeats: int) -> dict[str, float]:
    parts: dict[str, list[float]] = {"forward": [], "loss": [], "backward": [], "total": []}
    for k in range(repeats + 1):
        t0 = time.perf_counter()
        preds = model(batch)
        t1 = time.perf_counter()
        loss, _ = model.loss(preds, batch)
        t2 = time.perf_counter()
        model.zero_grad(set_to_none=True)
        loss.backward()
        t3 = time.perf_counter()
        if k:  # the first step warms up
            for name, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t3 - t0), strict=True):
                parts[name].append(dt)
    return {k: statistics.median(v) * 1000 for k, v in parts.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", default="small")
    ap.add_argument("--config", default=str(REPO / "config/models/pointpillars.yaml"))
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--random", type=int, default=0, help="points per random frame (0: mini-VoD frames)")
    ap.add_argument("--data-root", type=Path, default=None)
    ap.add_argument("--modality", default="L")
    ap.add_argument("--override", default="{}", help='JSON of config keys to change, e.g. \'{"vfe_channels": 16}\'')
    ap.add_argument("--precision", choices=("fp32", "bf16"), default="fp32", help="the detector's precision")
    args = ap.parse_args()

    cfg = load_model_config(args.config, args.scale)
    cfg = model_config_from_dict({**cfg.to_dict(), **json.loads(args.override)})
    if args.random:
        samples = random_frames(args.batch, args.random)
    else:
        samples = mini_vod_frames(args.data_root, args.modality, max(args.batch, 12), cfg.point_cloud_range)
    samples = samples[: args.batch]
    batch = collate([{k: s[k] for k in ("points", "gt_boxes", "gt_labels", "frame")} for s in samples])
    torch.manual_seed(0)
    model = build_detector(cfg).train()
    model.precision = args.precision
    print(f"scale {args.scale} ({args.precision}): grid {cfg.grid_size[:2]}, feature map {cfg.feature_map_size}, "
          f"{sum(p.numel() for p in model.parameters()):,} parameters; batch of {args.batch} frames, "
          f"{len(batch['points']) / args.batch:,.0f} points per frame")
    for threads in args.threads:
        torch.set_num_threads(threads)
        t = time_steps(model, batch, args.repeats)
        print(f"  {threads} thread(s): forward {t['forward']:.0f} ms, loss {t['loss']:.0f} ms, "
              f"backward {t['backward']:.0f} ms, total {t['total']:.0f} ms per batch "
              f"({t['total'] / args.batch:.1f} ms per frame)")


if __name__ == "__main__":
    main()
