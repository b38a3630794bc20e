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


class BEVResBackbone(nn.Module):
    """BEV canvas (B, C_in, ny, nx) -> (B, sum(num_upsample_filters), ny / stride, nx / stride)."""

    def __init__(self, in_channels: int, layer_nums: tuple[int, ...], layer_strides: tuple[int, ...],
                 num_filters: tuple[int, ...], upsample_strides: tuple[int, ...],
                 num_upsample_filters: tuple[int, ...], bn_eps: float, bn_momentum: float):
        super().__init__()
        self.blocks, self.deblocks = nn.ModuleList(), nn.ModuleList()
        c_in = in_channels
        for n, s, c, up, c_up in zip(layer_nums, layer_strides, num_filters, upsample_strides,
                                     num_upsample_filters, strict=True):
            blocks = [BasicBlock(c_in, c, s, True, bn_eps, bn_momentum)]
            blocks += [BasicBlock(c, c, 1, False, bn_eps, bn_momentum) for _ in range(n)]
            self.blocks.append(nn.Sequential(*blocks))
            self.deblocks.append(nn.Sequential(nn.ConvTranspose2d(c, c_up, up, stride=up, bias=False),
                                               nn.BatchNorm2d(c_up, bn_eps, bn_momentum), nn.ReLU()))
            c_in = c
        self.out_channels = sum(num_upsample_filters)

    def forward(self, x: Tensor) -> Tensor:
        ups = []
        for block, deblock in zip(self.blocks, self.deblocks, strict=True):
            x = block(x)
            ups.append(deblock(x))
        return torch.cat(ups, dim=1)
