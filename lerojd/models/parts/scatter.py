"""PointPillarScatter: pillar features -> dense BEV canvas (docs/pointpillars.md, section 1.3)."""

from __future__ import annotations

import torch
from torch import Tensor, nn


class PointPillarScatter(nn.Module):
    """Stage 3: scatter pillar features into a (B, C, ny, nx) map; rows are y, columns are x."""

    def __init__(self, grid_size: tuple[int, int, int]):
        super().__init__()
        self.nx, self.ny = grid_size[0], grid_size[1]

    def forward(self, features: Tensor, coords: Tensor, batch_size: int) -> Tensor:
        """features (M, C), coords (M, 3) (sample, iy, ix) -> canvas (B, C, ny, nx), zero where empty.

        The canvas is built channels-last, and returned in that memory format (a permuted view):
        CPU convolutions run faster on it, and the head's channel matmul needs no copy.
        """
        c, device = features.shape[1], features.device
        # under autocast the canvas is built in the compute dtype: the first convolution would otherwise cast
        # the whole (mostly empty) map, and its gradient back, instead of the M pillar features
        dtype = torch.get_autocast_dtype(device.type) if torch.is_autocast_enabled(device.type) else features.dtype
        canvas = features.new_zeros((batch_size, self.ny * self.nx, c), dtype=dtype)
        canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features.to(dtype)
        return canvas.view(batch_size, self.ny, self.nx, c).permute(0, 3, 1, 2)
