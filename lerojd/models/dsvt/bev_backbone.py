"""BaseBEVResBackbone: levels of residual blocks, each upsampled to a common stride and concatenated
(docs/dsvt.md, section 1.6).

A level is a BasicBlock with the level's stride and a 1x1 projection shortcut, then `layer_num` plain
BasicBlocks; a BasicBlock is Conv3x3 (no bias) + BN + ReLU + Conv3x3 + BN, plus the shortcut, then ReLU.
Each level's output goes through ConvTranspose2d (kernel = stride, no bias) + BN + ReLU. Paper scale: [1, 2, 2]
blocks, strides [1, 2, 2], filters [128, 128, 256], upsampled by [1, 2, 4] to 128 channels each: 384 channels at
the pillar grid's resolution.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerojd.models.parts.backbone import BaseBEVBackbone


class BasicBlock(nn.Module):
    """ResNet basic block; `project` adds a strided 1x1 conv + BN on the shortcut."""

    def __init__(self, c_in: int, c_out: int, stride: int, project: bool, eps: float, momentum: float):
        super().__init__()
        self.body = nn.Sequential(
            nn.Conv2d(c_in, c_out, 3, stride=stride, padding=1, bias=False), nn.BatchNorm2d(c_out, eps, momentum),
            nn.ReLU(), nn.Conv2d(c_out, c_out, 3, padding=1, bias=False), nn.BatchNorm2d(c_out, eps, momentum))
        self.shortcut = nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride=stride, bias=False),
                                      nn.BatchNorm2d(c_out, eps, momentum)) if project else nn.Identity()

    def forward(self, x: Tensor) -> Tensor:
        return torch.relu(self.body(x) + self.shortcut(x))


class BEVResBackbone(BaseBEVBackbone):
    """BEV canvas (B, C_in, ny, nx) -> (B, sum(num_upsample_filters), ny / stride, nx / stride); a level is a
    projecting BasicBlock with the level's stride, then `layer_num` plain BasicBlocks."""

    @staticmethod
    def level(c_in: int, c_out: int, stride: int, layer_num: int, eps: float, momentum: float) -> nn.Sequential:
        blocks = [BasicBlock(c_in, c_out, stride, True, eps, momentum)]
        blocks += [BasicBlock(c_out, c_out, 1, False, eps, momentum) for _ in range(layer_num)]
        return nn.Sequential(*blocks)
