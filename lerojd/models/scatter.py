"""PointPillarScatter: pillar features -> dense BEV canvas (reference/pointpillars_eval_kd.md 1.2)."""

from __future__ import annotations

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
        c = features.shape[1]
        canvas = features.new_zeros((batch_size, self.ny * self.nx, c))
        canvas[coords[:, 0], coords[:, 1] * self.nx + coords[:, 2]] = features
        return canvas.view(batch_size, self.ny, self.nx, c).permute(0, 3, 1, 2)
