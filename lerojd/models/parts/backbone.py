"""BaseBEVBackbone: strided conv blocks, each upsampled to a common stride and concatenated.

docs/pointpillars.md, section 1.4: block = [ZeroPad2d(1) +] Conv3x3(stride s, no bias) + BN + ReLU,
then `layer_num` x [Conv3x3 pad 1 + BN + ReLU]; deblock = ConvTranspose2d(k = s, stride = s, no bias)
+ BN + ReLU (also for stride 1). Paper scale: [3, 5, 5] layers, [64, 128, 256] filters, strides 2, 2, 2,
upsampled by 1, 2, 4 to 128 channels each: 384 channels at stride 2.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn


def _conv_bn_relu(c_in: int, c_out: int, stride: int, eps: float, momentum: float) -> list[nn.Module]:
    # padding=1 in the conv equals OpenPCDet's ZeroPad2d(1) + Conv(padding=0), without the padded copy
    return [nn.Conv2d(c_in, c_out, 3, stride=stride, padding=1, bias=False),
            nn.BatchNorm2d(c_out, eps=eps, momentum=momentum), nn.ReLU()]


class BaseBEVBackbone(nn.Module):
    """Stage 4: BEV canvas -> multi-scale feature map at the head's stride.

    Subclasses change what a level is (`level`); the upsampling and concatenation stay."""

    def __init__(self, in_channels: int, layer_nums: tuple[int, ...], layer_strides: tuple[int, ...],
                 num_filters: tuple[int, ...], upsample_strides: tuple[int, ...],
                 num_upsample_filters: tuple[int, ...], bn_eps: float, bn_momentum: float):
        super().__init__()
        self.blocks = nn.ModuleList()
        self.deblocks = nn.ModuleList()
        c_in = in_channels
        for n, s, c, up, c_up in zip(layer_nums, layer_strides, num_filters, upsample_strides,
                                     num_upsample_filters, strict=True):
            self.blocks.append(self.level(c_in, c, s, n, bn_eps, bn_momentum))
            self.deblocks.append(nn.Sequential(
                nn.ConvTranspose2d(c, c_up, up, stride=up, bias=False),
                nn.BatchNorm2d(c_up, eps=bn_eps, momentum=bn_momentum), nn.ReLU(),
            ))
            c_in = c
        self.out_channels = sum(num_upsample_filters)

    @staticmethod
    def level(c_in: int, c_out: int, stride: int, layer_num: int, eps: float, momentum: float) -> nn.Sequential:
        """One strided Conv + BN + ReLU, then `layer_num` unstrided ones."""
        layers = _conv_bn_relu(c_in, c_out, stride, eps, momentum)
        for _ in range(layer_num):
            layers += _conv_bn_relu(c_out, c_out, 1, eps, momentum)
        return nn.Sequential(*layers)

    def forward(self, x: Tensor) -> Tensor:
        """x (B, C_in, ny, nx) -> (B, sum(num_upsample_filters), ny / stride, nx / stride)."""
        ups = []
        for block, deblock in zip(self.blocks, self.deblocks, strict=True):
            x = block(x)
            ups.append(deblock(x))
        return torch.cat(ups, dim=1)
