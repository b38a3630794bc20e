"""AnchorHeadSingle: three 1x1 convs on the BEV feature map (docs/pointpillars.md, section 1.5)."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn


class AnchorHead(nn.Module):
    """Stage 5: feature map -> per-anchor class logits, box encodings and direction logits.

    A = classes x rotations anchors per location; channel a * K + k of `cls` is anchor a's class-k logit,
    matching the anchors' flattened (y, x, class, rot) order. The three 1x1 convolutions are evaluated
    as one matrix product on the channels-last map (the same function, and it yields the (B, H, W, C)
    layout directly; torch's CPU path for 1x1 convolutions is slow in the backward pass).
    """

    def __init__(self, in_channels: int, anchors_per_location: int, num_classes: int, num_dir_bins: int,
                 cls_prior: float):
        super().__init__()
        a = anchors_per_location
        self.conv_cls = nn.Conv2d(in_channels, a * num_classes, 1)
        self.conv_box = nn.Conv2d(in_channels, a * 7, 1)
        self.conv_dir = nn.Conv2d(in_channels, a * num_dir_bins, 1)
        nn.init.constant_(self.conv_cls.bias, -math.log((1 - cls_prior) / cls_prior))  # focal-loss prior
        nn.init.normal_(self.conv_box.weight, mean=0.0, std=0.001)

    def forward(self, x: Tensor) -> dict[str, Tensor]:
        """x (B, C, H, W) -> {"cls": (B, H, W, A*K), "box": (B, H, W, A*7), "dir": (B, H, W, A*bins)}."""
        convs = (self.conv_cls, self.conv_box, self.conv_dir)
        weight = torch.cat([c.weight.flatten(1) for c in convs])
        bias = torch.cat([c.bias for c in convs])
        out = F.linear(x.permute(0, 2, 3, 1), weight, bias)
        cls, box, dir_ = out.split([c.out_channels for c in convs], dim=-1)
        return {"cls": cls, "box": box, "dir": dir_}
