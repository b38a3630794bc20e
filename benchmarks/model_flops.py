"""Floating-point operations of PointPillars' dense network in one training step, per part.

Counts, with torch's own FLOP counter (`torch.utils.flop_counter`: convolutions and matrix products, one
multiply-add = 2 FLOPs), the forward and backward pass of the BEV backbone's blocks, its upsampling
deblocks and the anchor head on a batch of `--batch` canvases, and prints them per frame and as shares.
Pillarisation, the VFE, targets and the loss are left out: their cost is per point or per anchor, not per
grid cell (`benchmarks/profile_train.py` times every part). FLOPs are not time: on a CPU the BatchNorm and
ReLU passes between the convolutions are memory-bound, so a part's share of the step time differs from its
share of the FLOPs (docs/protocol.md, section 8.1). `--override` tries other sizes before training them:

    .venv/bin/python benchmarks/model_flops.py --scale small
    .venv/bin/python benchmarks/model_flops.py --scale small --override '{"num_upsample_filters":[16,16,16]}'
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from torch.utils.flop_counter import FlopCounterMode

from lerojd.models import build_detector, load_model_config, model_config_from_dict

REPO = Path(__file__).resolve().parents[1]
PARTS = ("blocks", "deblocks", "head")


def counted_flops(step) -> float:
    """FLOPs of everything `step()` runs, by torch's global count (module attribution is not used: it counts
    a backward convolution under both the module that ran it and its consumer)."""
    with FlopCounterMode(display=False) as counter:
        step()
    return float(counter.get_total_flops())


def dense_step_flops(cfg, batch: int) -> dict[str, float]:
    """FLOPs of one forward + backward of backbone and head on `batch` canvases, per part, per frame. Each
    part runs on its own, on inputs that want a gradient as they do inside the network (the canvas does not),
    so every convolution is counted once; a convolution's FLOPs do not depend on the gradient's values."""
    model = build_detector(cfg).train()
    nx, ny, _ = cfg.grid_size
    canvas = torch.randn(batch, model.vfe.out_channels, ny, nx).contiguous(memory_format=torch.channels_last)
    features: list[torch.Tensor] = []
    maps: list[torch.Tensor] = []

    def blocks():  # as BaseBEVBackbone.forward chains them: each block reads the previous one's output
        x, outs = canvas, []
        for block in model.backbone.blocks:
            x = block(x)
            outs.append(x)
        sum(o.sum() for o in outs).backward()
        features.extend(o.detach().requires_grad_() for o in outs)

    def deblocks():
        ups = torch.cat([deblock(f) for deblock, f in zip(model.backbone.deblocks, features, strict=True)], dim=1)
        ups.sum().backward()
        maps.append(ups.detach().requires_grad_())

    def head():
        sum(v.float().sum() for v in model.head(maps[0]).values()).backward()

    return {name: counted_flops(step) / batch for name, step in zip(PARTS, (blocks, deblocks, head), strict=True)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scale", default="small")
    ap.add_argument("--config", default=str(REPO / "config/models/pointpillars.yaml"))
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--override", default="{}", help='JSON of config keys to change, e.g. \'{"vfe_channels": 8}\'')
    args = ap.parse_args()
    cfg = load_model_config(args.config, args.scale)
    if cfg.DETECTOR != "pointpillars":
        raise SystemExit(f"error: {args.config}: counts PointPillars' dense network only, not {cfg.DETECTOR}")
    cfg = model_config_from_dict({**cfg.to_dict(), **json.loads(args.override)})
    flops = dense_step_flops(cfg, args.batch)
    total = sum(flops.values())
    print(f"PointPillars {args.scale} {args.override}: grid {cfg.grid_size[0]} x {cfg.grid_size[1]}, "
          f"forward + backward per frame (batch {args.batch})")
    for part, value in flops.items():
        print(f"  {part:9s} {value / 1e6:8.1f} MFLOP  {100 * value / total:4.0f} %")
    print(f"  {'total':9s} {total / 1e6:8.1f} MFLOP")


if __name__ == "__main__":
    main()
