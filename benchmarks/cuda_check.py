"""The CUDA path users take, in one command: train, predict, evaluate per detector, and CUDA against the CPU.

Where CUDA exists, on a generated mini-VoD (`--frames` frames, in a temporary folder), for each detector
(PointPillars, DSVT-P, Voxel R-CNN) at `--scale` (default paper):
1. `lerojd train` for one epoch (a few optimiser steps) with `--device cuda`, then `lerojd predict` and
   `lerojd evaluate` on its weights, exactly as the workflow's rules call them;
2. a forward pass of those weights on the same val batch on CUDA and on the CPU, both in fp32 with TF32 off;
   every output tensor must agree within `--tolerance` of its largest magnitude (default 1e-3: float sums in
   another order, scatter atomics);
3. the median time of `--steps` training steps (forward, loss, backward, optimiser) on CUDA.
Without CUDA it prints that it skipped and exits 0. `--device cpu` runs the same path on the CPU (used by
the test suite at small scale, where step 2 compares the CPU with itself).

    .venv/bin/python benchmarks/cuda_check.py
    .venv/bin/python benchmarks/cuda_check.py --scale small --frames 16 --device cpu
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch
import yaml

REPO = Path(__file__).resolve().parents[1]
DETECTORS = {  # detector -> (model config, paper train config)
    "pointpillars": ("config/models/pointpillars.yaml", "config/train/paper.yaml"),
    "dsvt_p": ("config/models/dsvt_p.yaml", "config/train/paper_dsvt_p.yaml"),
    "voxel_rcnn": ("config/models/voxel_rcnn.yaml", "config/train/paper_voxel_rcnn.yaml"),
}


def lerojd(*args: str | Path) -> None:
    """Run one `lerojd` stage as a rule does; its output is shown only when it fails."""
    cmd = [sys.executable, "-m", "lerojd.cli", *map(str, args)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        sys.exit(f"cuda_check: {' '.join(cmd[3:5])} failed (exit {done.returncode}):\n{done.stdout}{done.stderr}")


def prepare_data(work: Path, frames: int) -> dict[str, Path]:
    root, split = work / "vod", work / "split"
    lerojd("synth", "--out", root, "--frames", frames)
    lerojd("split", "--data-root", root, "--method", "sequences", "--out-dir", split)
    lerojd("dedup", "--data-root", root, "--split-dir", split, "--out", work / "base.npz",
           "--manifest", work / "base.json")
    return {"root": root, "split": split, "base": work / "base.npz"}


def one_epoch_config(source: Path, out: Path) -> Path:
    """The detector's train config, cut to one epoch (the stopping rule then ends it)."""
    doc = yaml.safe_load(source.read_text())
    doc.update(max_epochs_first=1, min_epochs=1, patience=1, num_workers=0)
    out.write_text(yaml.safe_dump(doc))
    return out


def train_predict_evaluate(detector: str, data: dict[str, Path], work: Path, scale: str, device: str) -> dict:
    model_cfg, train_cfg = (REPO / p for p in DETECTORS[detector])
    run = work / detector
    run.mkdir()
    t0 = time.perf_counter()
    lerojd("train", "--data-root", data["root"], "--split-dir", data["split"], "--base", data["base"],
           "--modality", "RL", "--model-config", model_cfg, "--scale", scale,
           "--train-config", one_epoch_config(train_cfg, run / "train.yaml"), "--device", device,
           "--weights-out", run / "weights.pt", "--metrics-out", run / "metrics.json", "--log", run / "train.log",
           "--checkpoint-dir", run / "checkpoints", "--no-progress")
    t1 = time.perf_counter()
    lerojd("predict", "--weights", run / "weights.pt", "--data-root", data["root"], "--split-dir", data["split"],
           "--split", "test", "--base", data["base"], "--device", device, "--out-dir", run / "predictions")
    lerojd("evaluate", "--gt-dir", data["root"] / "lidar/training/label_2", "--pred-dir", run / "predictions",
           "--frames", data["split"] / "test.txt", "--out", run / "test_metrics.json")
    metrics = json.loads((run / "test_metrics.json").read_text())
    return {"weights": run / "weights.pt", "train_s": t1 - t0, "mAP": metrics["entire"]["mAP"]["3d"]}


def val_batch(weights: Path, data: dict[str, Path], n: int = 2) -> tuple[torch.nn.Module, dict]:
    """The trained model (CPU, fp32, eval) and a collated batch of `n` val frames."""
    from lerojd.data.dataset import DetectionDataset, FrameAssembler, load_index_set
    from lerojd.data.vod import VodLayout, read_frame_ids
    from lerojd.models import build_detector, collate, model_config_from_dict
    from lerojd.training import checkpoint

    ckpt = checkpoint.load(weights)
    cfg = model_config_from_dict(ckpt["model_config"])
    assembler = FrameAssembler(VodLayout(data["root"]), "RL", base=load_index_set(data["base"]))
    frames = read_frame_ids(data["split"] / "val.txt")[:n]
    dataset = DetectionDataset(assembler, frames, point_range=cfg.point_cloud_range)
    model = build_detector(cfg)
    model.load_state_dict(ckpt["model"])
    model.precision = "fp32"
    return model.eval(), collate([dataset[i] for i in range(len(dataset))])


def to_device(value, device):
    if isinstance(value, torch.Tensor):
        return value.to(device)
    if isinstance(value, dict):
        return {k: to_device(v, device) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(to_device(v, device) for v in value)
    return value


def float_tensors(value, prefix: str = "") -> dict[str, torch.Tensor]:
    """Every floating-point tensor in a (nested) forward output, by its path."""
    if isinstance(value, torch.Tensor):
        return {prefix: value} if value.is_floating_point() else {}
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, (list, tuple)) else ()
    out = {}
    for key, v in items:
        out.update(float_tensors(v, f"{prefix}.{key}" if prefix else str(key)))
    return out


def forward_difference(model, batch, device: str) -> tuple[float, str]:
    """Largest |device - cpu| over all outputs, relative to that output's largest |cpu| value, and its name."""
    torch.backends.cuda.matmul.allow_tf32 = False
    torch.backends.cudnn.allow_tf32 = False
    with torch.no_grad():
        reference = {k: v.double() for k, v in float_tensors(model(batch)).items()}
        moved = to_device(model, device)
        other = {k: v.double().cpu() for k, v in float_tensors(moved(to_device(batch, device))).items()}
    model.to("cpu")
    if set(reference) != set(other):
        sys.exit(f"cuda_check: the outputs differ in their keys: {sorted(set(reference) ^ set(other))}")
    worst, where = 0.0, ""
    for key, ref in reference.items():
        if ref.shape != other[key].shape:
            sys.exit(f"cuda_check: output {key} has shape {tuple(other[key].shape)} on {device}, "
                     f"{tuple(ref.shape)} on the CPU")
        scale = max(float(ref.abs().max()) if ref.numel() else 0.0, 1e-6)
        diff = float((other[key] - ref).abs().max()) / scale if ref.numel() else 0.0
        if diff >= worst:
            worst, where = diff, key
    return worst, where


def step_time(model, batch, device: str, steps: int) -> float:
    """Median ms of a training step (forward, loss, backward, Adam step) after one warm-up step."""
    model = to_device(model, device).train()
    batch = to_device(batch, device)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4)
    times = []
    for k in range(steps + 1):
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        loss, _ = model.loss(model(batch), batch)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        if k:
            times.append(time.perf_counter() - t0)
    model.to("cpu")
    return statistics.median(times) * 1000


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda", help="cuda (default; skipped without CUDA) or cpu")
    ap.add_argument("--scale", default="paper", help="model scale: paper (default) or small")
    ap.add_argument("--frames", type=int, default=24, help="mini-VoD frames generated")
    ap.add_argument("--detectors", nargs="+", default=list(DETECTORS), choices=list(DETECTORS))
    ap.add_argument("--steps", type=int, default=5, help="training steps timed per detector")
    ap.add_argument("--tolerance", type=float, default=1e-3, help="largest relative CUDA - CPU output difference")
    args = ap.parse_args()

    if args.device.startswith("cuda") and not torch.cuda.is_available():
        print(f"cuda_check: skipped: no CUDA device (torch {torch.__version__}, CUDA build {torch.version.cuda})")
        return
    name = torch.cuda.get_device_name() if args.device.startswith("cuda") else "CPU"
    print(f"cuda_check: {args.device} ({name}), torch {torch.__version__}, scale {args.scale}, "
          f"{args.frames} mini-VoD frames")
    failed = []
    with tempfile.TemporaryDirectory(prefix="lerojd_cuda_check_") as tmp:
        work = Path(tmp)
        data = prepare_data(work, args.frames)
        for detector in args.detectors:
            run = train_predict_evaluate(detector, data, work, args.scale, args.device)
            model, batch = val_batch(run["weights"], data)
            diff, where = forward_difference(model, batch, args.device)
            ms = step_time(model, batch, args.device, args.steps)
            ok = diff <= args.tolerance
            failed += [] if ok else [detector]
            print(f"  {detector}: train 1 epoch {run['train_s']:.1f} s, predict + evaluate ok (test 3D mAP "
                  f"{run['mAP']:.2f} after one epoch); forward {args.device} vs cpu: max rel. diff {diff:.2e} "
                  f"({where}) {'<=' if ok else '>'} {args.tolerance:g}; training step {ms:.1f} ms "
                  f"(batch of {len(batch['frames'])})")
    if failed:
        sys.exit(f"cuda_check: FAILED: {', '.join(failed)} differ from the CPU by more than {args.tolerance:g}")
    print("cuda_check: passed")


if __name__ == "__main__":
    main()
