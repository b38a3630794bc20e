"""Training throughput at both model scales, and the achieved FLOP/s of a training step.

For each scale (`small`, `paper`) this script builds the detector and the training config of that scale,
assembles augmented RL (or other modality) samples of a mini-VoD (lidar: the de-duplicated, cropped
base cloud, as `lerojd dedup` makes it; camera field of view), and times full training steps
(collate, forward, target assignment and loss, backward, gradient clipping, Adam step) after a warm-up
step. It counts the FLOPs of one step with `torch.utils.flop_counter.FlopCounterMode` (matmuls and
convolutions, forward and backward) and divides the achieved FLOP/s by the dense float32 matmul FLOP/s
of this machine, measured in the same run. Sample assembly is timed separately (cached in training at
small scale). Timings on a shared machine are noisy; the script reports the median step.

    .venv/bin/python benchmarks/train.py                    # generates a 24-frame mini-VoD in a temp dir
    .venv/bin/python benchmarks/train.py --data-root DIR --frames 16 --json out.json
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
from torch.utils.flop_counter import FlopCounterMode

from lerojd.data.dedup import base_indices
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar
from lerojd.datasets import DetectionDataset, FrameAssembler
from lerojd.models import batch_to, build_detector, collate, load_model_config
from lerojd.schedule import one_cycle
from lerojd.train_config import load_train_config

REPO = Path(__file__).resolve().parents[1]
DEDUP_CROP = (0.0, -25.6, 52.2, 25.6)  # lidar-frame x/y crop of config/config.yaml's dedup stage


def matmul_flops_per_s(n: int = 2048, repeats: int = 5) -> float:
    """Best-of-`repeats` dense float32 matmul FLOP/s (2 n^3 per product) on the CPU."""
    a, b = torch.randn(n, n), torch.randn(n, n)
    torch.mm(a, b)
    best = min(_timed(lambda: torch.mm(a, b)) for _ in range(repeats))
    return 2 * n**3 / best


def _timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def training_step(model, optimizer, batch, lr: float, beta1: float, grad_clip: float) -> float:
    for group in optimizer.param_groups:
        group["lr"], group["betas"] = lr, (beta1, group["betas"][1])
    loss, _ = model.loss(model(batch), batch)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(model.parameters(), grad_clip)
    optimizer.step()
    return float(loss.detach())


def bench_scale(scale: str, root: Path, frames: list[str], modality: str, steps: int) -> dict:
    model_cfg = load_model_config(REPO / "config/models/pointpillars.yaml", scale)
    train_cfg = load_train_config(REPO / f"config/train/{scale}.yaml")
    layout = VodLayout(root)
    # the base set as `lerojd dedup` builds it: the release's radar-view crop, duplicates removed
    base = IndexSet(frames, [base_indices(read_lidar(layout.lidar_bin(f)), DEDUP_CROP)[0] for f in frames])
    lidar_base = base if "L" in modality else None
    assembler = FrameAssembler(layout, modality, base=lidar_base, config=train_cfg.data)
    dataset = DetectionDataset(assembler, frames, augment_config=train_cfg.augment,
                               point_range=model_cfg.point_cloud_range, training=True)
    bs = train_cfg.batch_size
    t = time.perf_counter()
    samples = [dataset[(0, i % len(frames))] for i in range(bs * (steps + 1))]
    assemble_s = (time.perf_counter() - t) / len(samples)
    batches = [collate(samples[i * bs:(i + 1) * bs]) for i in range(steps + 1)]

    torch.manual_seed(0)
    model = build_detector(model_cfg).train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4, betas=(0.95, train_cfg.beta2),
                                  weight_decay=train_cfg.weight_decay)
    lr, beta1 = one_cycle(0, 100, train_cfg.schedule)
    with FlopCounterMode(display=False) as counter:
        training_step(model, optimizer, batch_to(batches[0], "cpu"), lr, beta1, train_cfg.grad_clip)
    flops = counter.get_total_flops()
    times = [_timed(lambda b=b: training_step(model, optimizer, b, lr, beta1, train_cfg.grad_clip))
             for b in batches[1:]]
    step_s = statistics.median(times)
    return {
        "scale": scale, "modality": modality, "batch_size": bs, "steps_timed": steps,
        "grid": list(model_cfg.grid_size[:2]), "parameters": sum(p.numel() for p in model.parameters()),
        "points_per_frame": float(np.mean([len(s["points"]) for s in samples])),
        "step_s_median": step_s, "train_frames_per_s": bs / step_s, "assemble_s_per_frame": assemble_s,
        "gflop_per_step": flops / 1e9, "achieved_gflop_per_s": flops / step_s / 1e9,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-root", type=Path, help="a VoD layout (default: generate a mini-VoD)")
    parser.add_argument("--frames", type=int, default=24, help="frames to generate / use")
    parser.add_argument("--modality", default="RL", choices=("L", "RL", "R"))
    parser.add_argument("--scales", nargs="+", default=["small", "paper"])
    parser.add_argument("--steps", type=int, nargs="+", default=[6, 2], help="timed steps per scale")
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        root = args.data_root
        if root is None:
            from lerojd.data.synth import generate

            root = Path(tmp) / "vod"
            generate(root, n_frames=args.frames, seed=0)
        layout = VodLayout(root)
        frames = sorted(p.stem for p in (layout.root / "lidar/training/velodyne").glob("*.bin"))[:args.frames]
        before = matmul_flops_per_s()
        runs = [bench_scale(scale, root, frames, args.modality, steps)
                for scale, steps in zip(args.scales, args.steps, strict=True)]
        # the best of two measurements, before and after the steps (other load on a shared machine)
        peak = max(before, matmul_flops_per_s())
        results = {"threads": torch.get_num_threads(), "matmul_gflop_per_s": peak / 1e9, "scales": runs}
        print(f"dense float32 matmul (2048^2): {peak / 1e9:.1f} GFLOP/s on {torch.get_num_threads()} threads")
        for r in runs:
            r["share_of_matmul_peak"] = r["achieved_gflop_per_s"] * 1e9 / peak
            print(f"{r['scale']:>6}: {r['train_frames_per_s']:.2f} train frames/s ({args.modality}, batch "
                  f"{r['batch_size']}, median step {r['step_s_median']:.2f} s, grid {r['grid']}, "
                  f"{r['parameters'] / 1e6:.2f} M params, {r['points_per_frame']:.0f} points/frame); "
                  f"{r['gflop_per_step']:.1f} GFLOP/step -> {r['achieved_gflop_per_s']:.1f} GFLOP/s = "
                  f"{100 * r['share_of_matmul_peak']:.1f}% of matmul peak; assembly "
                  f"{1e3 * r['assemble_s_per_frame']:.1f} ms/frame")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
