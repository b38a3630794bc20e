"""Where the time of a training goes: a per-stage breakdown of a training step and of a val epoch.

Training step stages: data (sample assembly + augmentation + range mask + shuffle, from cached clouds, as
`cache_frames: true` trains), collate, pillarise, VFE, scatter, backbone, head, target assignment, loss,
backward, optimiser (gradient clipping + AdamW). Val epoch stages: data + collate, forward, decode + NMS,
label conversion (radar frame -> KITTI camera-frame rows), evaluation (`lerojd.evaluation.folder`).

Each stage is timed (wall clock, or with `--clock cpu` the process's CPU time) around the same calls the
engine makes, run one after the other (forward stages are run individually, so their sum is the forward
pass). The first `--warmup` steps are not counted. Mixed precision follows the train config's `precision`
key when the package has one.

The script imports `lerojd` from the Python path, so the same script profiles another revision:
`benchmarks/train.py --baseline REV` runs it against a worktree of REV.

    .venv/bin/python benchmarks/profile_train.py --data-root results/data/vod --split-dir results/data/split \
        --base results/data/base/indices.npz --modality R --threads 1
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import defaultdict
from contextlib import contextmanager, nullcontext
from pathlib import Path

import torch

from lerojd.data.dataset import DetectionDataset, FrameAssembler
from lerojd.data.indexsets import IndexSet
from lerojd.data.predictions import detections_to_labels
from lerojd.data.vod import VodLayout, read_frame_ids
from lerojd.evaluation.folder import evaluate
from lerojd.models import batch_to, build_detector, collate, load_model_config
from lerojd.training.config import load_train_config

REPO = Path(__file__).resolve().parents[1]
MODEL_KEYS = ("frame", "points", "gt_boxes", "gt_labels")


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}  # cpu: this process's CPU time


class Timer:
    """Accumulates the time per stage name on one of CLOCKS."""

    def __init__(self, clock: str):
        self.clock = CLOCKS[clock]
        self.times: dict[str, list[float]] = defaultdict(list)
        self.active = True

    @contextmanager
    def __call__(self, name: str):
        t = self.clock()
        yield
        if self.active:
            self.times[name].append(self.clock() - t)


def autocast_for(model, train_cfg):
    """The engine's autocast context when this revision has mixed precision, else a no-op."""
    if not hasattr(train_cfg, "precision"):  # revisions before mixed precision
        return nullcontext, "fp32"
    from lerojd.runtime.precision import autocast, resolve_precision

    precision = resolve_precision(getattr(train_cfg, "precision", "fp32"), torch.device("cpu"))
    return (lambda: autocast(precision, torch.device("cpu"))), precision


def staged_forward(model, batch, timer: Timer, amp):
    """The detector's forward pass, stage by stage, with Detector.forward's autocast region."""
    with timer("pillarise"):
        pillars = model.pillarizer(batch["points"])
    with timer("vfe"):
        features = model.vfe(pillars)
    with amp():
        with timer("scatter"):
            canvas = model.scatter(features, pillars.coords, len(batch["frames"]))
        with timer("backbone"):
            bev = model.backbone(canvas)
        with timer("head"):
            out = model.head(bev)
    return {**out, "bev_features": bev}


def staged_loss(model, preds, batch, timer: Timer):
    """Target assignment and the loss, timed apart (Detector.loss split in two)."""
    from lerojd.models import losses, targets

    with timer("targets"), torch.no_grad():
        labels, box_targets = targets.assign_targets(model.anchors, model.anchor_grid, model.anchor_classes,
                                                     batch["gt_boxes"], model.matched, model.unmatched)
    with timer("loss"):
        cls_preds, box_preds, dir_preds = losses.flat_anchor_maps(preds, model.cfg.num_classes, model.cfg.num_dir_bins)
        c = model.cfg
        total, _ = losses.detection_loss(
            cls_preds.float(), box_preds.float(), dir_preds.float(), labels, box_targets, model.anchors,
            num_classes=c.num_classes, focal_alpha=c.focal_alpha, focal_gamma=c.focal_gamma,
            smooth_l1_beta=c.smooth_l1_beta, code_weights=model.code_weights, dir_offset=c.dir_offset,
            num_dir_bins=c.num_dir_bins, cls_weight=c.cls_weight, loc_weight=c.loc_weight, dir_weight=c.dir_weight)
    return total


def profile(args) -> dict:
    torch.set_num_threads(args.threads)
    model_cfg = load_model_config(REPO / "config/models/pointpillars.yaml" if args.model_config is None
                                  else args.model_config, args.scale)
    if model_cfg.DETECTOR != "pointpillars":  # the stages timed below are PointPillars' modules
        raise SystemExit(f"error: {args.model_config}: profile_train.py times PointPillars' stages only; "
                         f"this config is {model_cfg.DETECTOR!r}")
    train_cfg = load_train_config(args.train_config or REPO / f"config/train/{args.scale}.yaml")
    layout = VodLayout(args.data_root)
    base = IndexSet.load(args.base) if "L" in args.modality else None
    assembler = FrameAssembler(layout, args.modality, base=base, config=train_cfg.data)
    train_frames = read_frame_ids(args.split_dir / "train.txt")[:args.train_frames]
    val_frames = read_frame_ids(args.split_dir / "val.txt")
    train = DetectionDataset(assembler, train_frames, augment_config=train_cfg.augment, seed=0,
                             point_range=model_cfg.point_cloud_range, training=True, cache=True)
    val = DetectionDataset(assembler, val_frames, point_range=model_cfg.point_cloud_range, cache=True)
    for ds in (train, val):  # fill the caches: training reads each frame from disk once
        for i in range(len(ds)):
            ds.raw(i)

    torch.manual_seed(0)
    model = build_detector(model_cfg)
    try:  # the engine's optimiser where this revision has the function
        from lerojd.training.engine import make_optimizer
        optimizer = make_optimizer(model, train_cfg)
    except ImportError:
        optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4, betas=(0.95, train_cfg.beta2),
                                      weight_decay=train_cfg.weight_decay)
    amp, precision = autocast_for(model, train_cfg)
    timer = Timer(args.clock)
    bs = train_cfg.batch_size
    n_steps = len(train_frames) // bs
    for step in range(n_steps):
        timer.active = step >= args.warmup
        model.train()
        with timer("data"):
            samples = [train[(0, step * bs + j)] for j in range(bs)]
        with timer("collate"):
            batch = batch_to(collate([{k: s[k] for k in MODEL_KEYS} for s in samples]), "cpu")
        preds = staged_forward(model, batch, timer, amp)
        loss = staged_loss(model, preds, batch, timer)
        with timer("backward"):
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
        with timer("optimiser"):
            torch.nn.utils.clip_grad_norm_(model.parameters(), train_cfg.grad_clip)
            optimizer.step()
    timer.active = True
    train_stages = dict(timer.times)

    # a val epoch, with the trained-for-a-few-steps model (its score map decides the NMS load)
    timer = Timer(args.clock)
    model.eval()
    gt = {f: assembler.labels(f) for f in val_frames}
    predicted = {}
    with torch.no_grad():
        for start in range(0, len(val), train_cfg.eval_batch_size):
            with timer("data"):
                samples = [val[i] for i in range(start, min(start + train_cfg.eval_batch_size, len(val)))]
                batch = batch_to(collate([{k: s[k] for k in MODEL_KEYS} for s in samples]), "cpu")
            with timer("forward"), amp():
                preds = model(batch)
            with timer("decode_nms"):
                dets = model.decode(preds)
            with timer("to_labels"):
                for sample, det in zip(samples, dets, strict=True):
                    predicted[sample["frame"]] = detections_to_labels(
                        det["boxes"].numpy(), det["scores"].numpy(), det["labels"].numpy(),
                        layout.calib(sample["frame"]))
    with timer("evaluate"):
        evaluate(gt, predicted)
    return {"threads": args.threads, "clock": args.clock, "scale": args.scale, "modality": args.modality,
            "precision": precision,
            "batch_size": bs, "steps_timed": n_steps - args.warmup, "val_frames": len(val_frames),
            "train_step_ms": {k: 1e3 * statistics.mean(v) for k, v in train_stages.items()},
            "val_epoch_s": {k: sum(v) for k, v in timer.times.items()}}


def print_report(r: dict) -> None:
    steps = r["train_step_ms"]
    total = sum(steps.values())
    print(f"{r['scale']} {r['modality']} {r['precision']}, {r['threads']} thread(s), batch {r['batch_size']}: "
          f"training step {total:.1f} ms ({1e3 * r['batch_size'] / total:.1f} frames/s)")
    for name, ms in steps.items():
        print(f"  {name:<10} {ms:8.2f} ms  {100 * ms / total:5.1f} %")
    val = r["val_epoch_s"]
    vt = sum(val.values())
    print(f"val epoch ({r['val_frames']} frames): {vt:.2f} s")
    for name, s in val.items():
        print(f"  {name:<10} {s:8.3f} s   {100 * s / vt:5.1f} %")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-root", type=Path, required=True)
    parser.add_argument("--split-dir", type=Path, required=True)
    parser.add_argument("--base", type=Path, required=True, help="base lidar index set (lerojd dedup)")
    parser.add_argument("--modality", default="R", choices=("L", "RL", "R"))
    parser.add_argument("--scale", default="small")
    parser.add_argument("--model-config", type=Path)
    parser.add_argument("--train-config", type=Path, help="default: config/train/<scale>.yaml")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--train-frames", type=int, default=96)
    parser.add_argument("--warmup", type=int, default=3)
    parser.add_argument("--clock", choices=tuple(CLOCKS), default="wall",
                        help="cpu: process CPU time, steadier than wall time on a shared machine (1 thread)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    result = profile(args)
    print_report(result)
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
