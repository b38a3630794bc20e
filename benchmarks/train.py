"""Training throughput at both model scales, against the machine's measured fp32 and bf16 peaks.

For each scale (`small`, `paper`) this script builds the detector and the training config of that scale
(its `precision`, when the package has one), assembles augmented samples of a mini-VoD (lidar: the
de-duplicated, cropped base cloud, as `lerojd dedup` makes it; camera field of view), and times full
training steps (collate, forward, target assignment and loss, backward, gradient clipping, AdamW step)
after warm-up steps, then one val pass (forward, decoding + NMS) over the same frames. It reports:
- train frames/s, val frames/s, and frames/s of an epoch (train + val pass) at the default split's
  219 / 67 train / val frames (`--epoch-frames`), per core (divided by the torch thread count);
- the FLOPs of one step (`torch.utils.flop_counter.FlopCounterMode`: matmuls and convolutions, forward and
  backward) over the step time, as a share of the peak of the step's precision measured in the same run:
  dense matmul (2048^3) and a 3x3 convolution 64 -> 64 on 128 x 128, batch 4, channels-last, in fp32 and bf16.

`--kd VARIANT ...` adds, per scale and variant, a KD student's training step (radar student, frozen teacher
on the `--modality` cloud of the same augmented frames: teacher forward, the variant's KD terms, e.g. the
rotated RoI align of feature-KD; the feature adapter in the optimiser) timed interleaved with a plain radar
step on the same batches, and reports the ratio; the teacher has random weights (its cost does not depend on
them, except label-KD's detections). Revisions without lerojd.kd skip these rows.

`--baseline REV` checks REV out into a temporary git worktree and runs this same script there (its own
configs, its own `lerojd`), on the same data, right after this revision's run, and prints the ratios: a
speed-up from one run on one machine. Timings on a shared machine are noisy; steps are medians.

    .venv/bin/python benchmarks/train.py                    # generates a 24-frame mini-VoD in a temp dir
    .venv/bin/python benchmarks/train.py --data-root results/data/vod --baseline 302b1d6 --threads 1
    .venv/bin/python benchmarks/train.py --scales small --steps 6 --kd feature joint
    .venv/bin/python benchmarks/train.py --scales small --steps 6 --threads 1 --model-configs \
        config/models/pointpillars.yaml config/models/dsvt_p.yaml config/models/voxel_rcnn.yaml
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

from lerojd.data.dataset import DetectionDataset, FrameAssembler
from lerojd.data.dedup import base_indices
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar
from lerojd.models import batch_to, build_detector, collate, load_model_config
from lerojd.training.config import load_train_config

REPO = Path(os.environ.get("LEROJD_BENCH_REPO", Path(__file__).resolve().parents[1]))  # the revision's configs
DEDUP_CROP = (0.0, -25.6, 52.2, 25.6)  # the release's lidar-frame x/y crop (dedup.crop_frame: lidar); timing only
MODEL_KEYS = ("frame", "points", "gt_boxes", "gt_labels")
DEFAULT_MODEL = "config/models/pointpillars.yaml"


def _best_time(fn, repeats: int = 5) -> float:
    fn()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def peaks() -> dict[str, float]:
    """Best-of-5 GFLOP/s of a dense matmul and a channels-last 3x3 convolution, fp32 and bf16 (CPU)."""
    out = {}
    for name, dtype in (("fp32", torch.float32), ("bf16", torch.bfloat16)):
        a, b = torch.randn(2048, 2048, dtype=dtype), torch.randn(2048, 2048, dtype=dtype)
        out[f"matmul_{name}"] = 2 * 2048**3 / _best_time(lambda a=a, b=b: torch.mm(a, b)) / 1e9
        x = torch.randn(4, 64, 128, 128, dtype=dtype).to(memory_format=torch.channels_last)
        conv = torch.nn.Conv2d(64, 64, 3, padding=1, bias=False).to(dtype=dtype, memory_format=torch.channels_last)
        with torch.no_grad():
            out[f"conv_{name}"] = 2 * 4 * 128 * 128 * 64 * 64 * 9 / _best_time(lambda x=x, c=conv: c(x)) / 1e9
    return out


def engine_parts(model, train_cfg):
    """(optimiser, autocast context factory, precision) as this revision's engine sets them up."""
    try:
        from lerojd.training.engine import make_optimizer
        optimizer = make_optimizer(model, train_cfg)
    except ImportError:  # revisions before the fused optimiser
        optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4, betas=(0.95, train_cfg.beta2),
                                      weight_decay=train_cfg.weight_decay)
    if not hasattr(train_cfg, "precision"):  # revisions before mixed precision: fp32
        return optimizer, "fp32"
    from lerojd.runtime.precision import resolve_precision

    precision = resolve_precision(train_cfg.precision, torch.device("cpu"))
    model.precision = precision
    return optimizer, precision


def training_step(model, optimizer, batch, grad_clip: float) -> float:
    loss, _ = model.loss(model(batch), batch)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(model.parameters(), grad_clip)
    optimizer.step()
    return float(loss.detach())


def bench_scale(scale: str, root: Path, frames: list[str], modality: str, steps: int, warmup: int,
                precision: str | None, model_config: str = "config/models/pointpillars.yaml") -> dict:
    model_cfg = load_model_config(REPO / model_config, scale)
    train_cfg = load_train_config(REPO / f"config/train/{scale}.yaml")
    if precision is not None and hasattr(train_cfg, "precision"):
        train_cfg = type(train_cfg).from_dict({**train_cfg.to_dict(), "precision": precision})
    layout = VodLayout(root)
    base = IndexSet(frames, [base_indices(read_lidar(layout.lidar_bin(f)), DEDUP_CROP)[0] for f in frames])
    assembler = FrameAssembler(layout, modality, base=base if "L" in modality else None, config=train_cfg.data)
    dataset = DetectionDataset(assembler, frames, augment_config=train_cfg.augment,
                               point_range=model_cfg.point_cloud_range, training=True)
    bs = train_cfg.batch_size
    samples = [dataset[(0, i % len(frames))] for i in range(bs * (steps + warmup))]
    batches = [batch_to(collate([{k: s[k] for k in MODEL_KEYS} for s in samples[i * bs:(i + 1) * bs]]), "cpu")
               for i in range(steps + warmup)]

    torch.manual_seed(0)
    model = build_detector(model_cfg).train()
    optimizer, used = engine_parts(model, train_cfg)
    for batch in batches[:warmup]:  # the first steps create oneDNN primitives and allocator pools
        training_step(model, optimizer, batch, train_cfg.grad_clip)
    with FlopCounterMode(display=False) as counter:
        training_step(model, optimizer, batches[0], train_cfg.grad_clip)
    flops = counter.get_total_flops()
    times = []
    for batch in batches[warmup:]:
        t = time.perf_counter()
        training_step(model, optimizer, batch, train_cfg.grad_clip)
        times.append(time.perf_counter() - t)
    step_s = statistics.median(times)

    model.eval()
    val = DetectionDataset(assembler, frames, point_range=model_cfg.point_cloud_range)
    eb = train_cfg.eval_batch_size
    t = time.perf_counter()
    with torch.no_grad():
        for start in range(0, len(val), eb):
            batch = collate([{k: val[i][k] for k in MODEL_KEYS} for i in range(start, min(start + eb, len(val)))])
            model.decode(model(batch_to(batch, "cpu")))
    val_s = (time.perf_counter() - t) / len(val)
    return {"scale": scale, "model_config": model_config, "modality": modality, "precision": used,
            "batch_size": bs, "steps_timed": steps,
            "grid": list(model_cfg.grid_size[:2]), "parameters": sum(p.numel() for p in model.parameters()),
            "points_per_frame": float(np.mean([len(s["points"]) for s in samples])),
            "step_s_median": step_s, "train_frames_per_s": bs / step_s, "val_frames_per_s": 1 / val_s,
            "gflop_per_step": flops / 1e9, "achieved_gflop_per_s": flops / step_s / 1e9}


def bench_kd(scale: str, root: Path, frames: list[str], teacher_modality: str, variant: str, steps: int,
             warmup: int, precision: str | None) -> dict | None:
    """Median KD student step against a plain radar step on the same batches (None without lerojd.kd)."""
    try:
        from lerojd.kd import Distiller, Teacher, collate_with_teacher, load_kd_config
    except ImportError:  # revisions before knowledge distillation
        return None
    model_cfg = load_model_config(REPO / "config/models/pointpillars.yaml", scale)
    train_cfg = load_train_config(REPO / f"config/train/{scale}.yaml")
    if precision is not None and hasattr(train_cfg, "precision"):
        train_cfg = type(train_cfg).from_dict({**train_cfg.to_dict(), "precision": precision})
    kd_cfg = load_kd_config(REPO / f"config/kd/{scale}.yaml").with_variant(variant)
    layout = VodLayout(root)
    base = IndexSet(frames, [base_indices(read_lidar(layout.lidar_bin(f)), DEDUP_CROP)[0] for f in frames])
    student_data = FrameAssembler(layout, "R", config=train_cfg.data)
    teacher_data = FrameAssembler(layout, teacher_modality, base=base if "L" in teacher_modality else None,
                                  config=train_cfg.data)
    dataset = DetectionDataset(student_data, frames, augment_config=train_cfg.augment,
                               point_range=model_cfg.point_cloud_range, training=True, teacher=teacher_data)
    bs = train_cfg.batch_size
    samples = [dataset[(0, i % len(frames))] for i in range(bs * (steps + warmup))]
    batches = [batch_to(collate_with_teacher(samples[i * bs:(i + 1) * bs]), "cpu") for i in range(steps + warmup)]

    torch.manual_seed(0)
    plain = build_detector(model_cfg).train()
    plain_opt, used = engine_parts(plain, train_cfg)
    torch.manual_seed(0)
    student = build_detector(model_cfg).train()
    teacher = Teacher(build_detector(model_cfg), bn_eval=kd_cfg.teacher_bn_eval)
    teacher.model.precision = used
    distiller = Distiller(kd_cfg, model_cfg, teacher if kd_cfg.needs_teacher else None)
    kd_opt, _ = engine_parts(torch.nn.ModuleList([student, distiller]), train_cfg)
    student.precision = used

    def kd_step(batch):
        loss, _ = distiller.loss(student, batch)
        kd_opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(list(student.parameters()) + list(distiller.parameters()), train_cfg.grad_clip)
        kd_opt.step()

    plain_times, kd_times, teacher_times = [], [], []
    for i, batch in enumerate(batches):  # interleaved: both see the same machine load
        t0 = time.perf_counter()
        training_step(plain, plain_opt, batch, train_cfg.grad_clip)
        t1 = time.perf_counter()
        kd_step(batch)
        t2 = time.perf_counter()
        if kd_cfg.needs_teacher:
            teacher(batch)
        t3 = time.perf_counter()
        if i >= warmup:
            plain_times.append(t1 - t0)
            kd_times.append(t2 - t1)
            teacher_times.append(t3 - t2)
    plain_s, kd_s = statistics.median(plain_times), statistics.median(kd_times)
    return {"scale": scale, "variant": variant, "teacher_modality": teacher_modality, "precision": used,
            "steps_timed": steps, "plain_step_s_median": plain_s, "kd_step_s_median": kd_s,
            "teacher_forward_s_median": statistics.median(teacher_times) if kd_cfg.needs_teacher else 0.0,
            "kd_over_plain": kd_s / plain_s}


def run(args) -> dict:
    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.data_root
        if root is None:
            from lerojd.data.synth import generate

            root = Path(tmp) / "vod"
            generate(root, n_frames=args.frames, seed=0)
        frames = sorted(p.stem for p in (VodLayout(root).root / "lidar/training/velodyne").glob("*.bin"))
        frames = frames[:args.frames]
        before = peaks()
        runs = [bench_scale(scale, root, frames, args.modality, steps, args.warmup, args.precision, config)
                for config in args.model_configs for scale, steps in zip(args.scales, args.steps, strict=True)]
        kd_runs = [r for scale, steps in zip(args.scales, args.steps, strict=True) for variant in args.kd
                   if (r := bench_kd(scale, root, frames, args.modality, variant, steps, args.warmup,
                                     args.precision)) is not None]
        after = peaks()  # the better of two measurements, before and after the steps (a shared machine)
    peak = {k: max(before[k], after[k]) for k in before}
    n_train, n_val = args.epoch_frames
    for r in runs:
        epoch_s = n_train / r["train_frames_per_s"] + n_val / r["val_frames_per_s"]
        r["epoch_frames_per_s"] = n_train / epoch_s
        r["epoch_frames_per_s_per_core"] = r["epoch_frames_per_s"] / args.threads
        p = r["precision"]
        r["share_of_conv_peak"] = r["achieved_gflop_per_s"] / peak[f"conv_{p}"]
        r["share_of_matmul_peak"] = r["achieved_gflop_per_s"] / peak[f"matmul_{p}"]
    return {"threads": args.threads, "peaks_gflop_per_s": peak, "scales": runs, "kd": kd_runs}


def report(result: dict, title: str) -> None:
    pk = result["peaks_gflop_per_s"]
    print(f"{title}: {result['threads']} thread(s); peaks GFLOP/s: matmul fp32 {pk['matmul_fp32']:.0f}, bf16 "
          f"{pk['matmul_bf16']:.0f}; conv3x3 fp32 {pk['conv_fp32']:.0f}, bf16 {pk['conv_bf16']:.0f}")
    for r in result["scales"]:
        name = Path(r.get("model_config", "pointpillars")).stem
        print(f"  {name} {r['scale']:>6} {r['precision']}: train {r['train_frames_per_s']:.2f} frames/s (step "
              f"{1e3 * r['step_s_median']:.0f} ms, batch {r['batch_size']}), val {r['val_frames_per_s']:.1f} frames/s, "
              f"epoch {r['epoch_frames_per_s']:.2f} frames/s ({r['epoch_frames_per_s_per_core']:.2f} per core); "
              f"{r['gflop_per_step']:.1f} GFLOP/step -> {r['achieved_gflop_per_s']:.1f} GFLOP/s = "
              f"{100 * r['share_of_conv_peak']:.1f}% of the {r['precision']} conv peak, "
              f"{100 * r['share_of_matmul_peak']:.1f}% of its matmul peak")
    for r in result.get("kd", []):
        print(f"  {r['scale']:>6} KD {r['variant']} (teacher {r['teacher_modality']}, student R): step "
              f"{1e3 * r['kd_step_s_median']:.0f} ms = {r['kd_over_plain']:.2f}x a plain R step "
              f"({1e3 * r['plain_step_s_median']:.0f} ms); teacher forward "
              f"{1e3 * r['teacher_forward_s_median']:.0f} ms")


def run_baseline(rev: str, args) -> dict:
    """This script against a temporary worktree of `rev` (its package and configs), same data and options."""
    with tempfile.TemporaryDirectory(prefix="lerojd_baseline_") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), rev], check=True,
                       capture_output=True)
        try:
            out = Path(tmp) / "baseline.json"
            cmd = [sys.executable, str(Path(__file__).resolve()), "--json", str(out), *child_args(args)]
            env = dict(os.environ, PYTHONPATH=str(tree), LEROJD_BENCH_REPO=str(tree))
            subprocess.run(cmd, check=True, env=env)
            return json.loads(out.read_text())
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], check=False)


def child_args(args) -> list[str]:
    out = ["--frames", str(args.frames), "--modality", args.modality, "--threads", str(args.threads),
           "--warmup", str(args.warmup), "--scales", *args.scales, "--steps", *map(str, args.steps),
           "--epoch-frames", *map(str, args.epoch_frames)] + (["--kd", *args.kd] if args.kd else [])
    if args.model_configs != [DEFAULT_MODEL]:  # older revisions know only PointPillars (and no such option)
        out += ["--model-configs", *args.model_configs]
    return out + (["--data-root", str(args.data_root)] if args.data_root else [])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-root", type=Path, help="a VoD layout (default: generate a mini-VoD)")
    parser.add_argument("--frames", type=int, default=24, help="frames to generate / use")
    parser.add_argument("--modality", default="RL", choices=("L", "RL", "R"))
    parser.add_argument("--scales", nargs="+", default=["small", "paper"])
    parser.add_argument("--steps", type=int, nargs="+", default=[10, 3], help="timed steps per scale")
    parser.add_argument("--warmup", type=int, default=2, help="untimed steps first")
    parser.add_argument("--threads", type=int, default=torch.get_num_threads(), help="torch threads")
    parser.add_argument("--precision", choices=("auto", "bf16", "fp32"), help="override the configs' precision")
    parser.add_argument("--model-configs", nargs="+", default=[DEFAULT_MODEL], metavar="YAML",
                        help="detector configs to time, relative to the repository (config/models/*.yaml)")
    parser.add_argument("--epoch-frames", type=int, nargs=2, default=[219, 67], metavar=("TRAIN", "VAL"),
                        help="train / val frames of the epoch that frames/s incl. the val pass refers to")
    parser.add_argument("--kd", nargs="+", default=[], metavar="VARIANT",
                        choices=("init", "logit", "feature", "label", "joint"),
                        help="also time a KD student's step of each variant against a plain radar step")
    parser.add_argument("--baseline", metavar="REV", help="also run this script on git revision REV, side by side")
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    result = run(args)
    report(result, "this revision" if args.baseline else "results")
    if args.baseline:
        base = run_baseline(args.baseline, args)
        report(base, f"baseline {args.baseline}")
        result["baseline"] = {"rev": args.baseline, **base}
        for new, old in zip(result["scales"], base["scales"], strict=True):
            print(f"  speed-up {new['scale']}: train {new['train_frames_per_s'] / old['train_frames_per_s']:.2f}x, "
                  f"epoch incl. val {new['epoch_frames_per_s'] / old['epoch_frames_per_s']:.2f}x")
        old_kd = {(r["scale"], r["variant"]): r for r in base.get("kd", [])}
        for new in result["kd"]:
            old = old_kd.get((new["scale"], new["variant"]))
            if old is not None:  # a baseline without lerojd.kd has no KD rows
                print(f"  speed-up {new['scale']} KD {new['variant']} step: "
                      f"{old['kd_step_s_median'] / new['kd_step_s_median']:.2f}x")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
