"""Voxels, mean VFE, the 3D sparse backbone (VoxelBackBone8x) and height compression (docs/voxel_rcnn.md,
sections 1-2).

Voxelisation is `lerojd.models.parts.pillars.pillarize` with a z size below the range: the same first-come
(radar first) rules for points per voxel and voxels per frame, and voxels come out ordered by
(sample, z, y, x) -- the order of `lerojd.ops.sparse_conv.linear_keys`. The mean VFE averages the kept
points' feature columns per voxel. The backbone: a submanifold input conv and level 1 at full
resolution, then three levels each opened by a strided sparse conv (3^3, stride 2; the last one without z
padding) and followed by submanifold convs, then a (3, 1, 1) conv with stride 2 along z. Every conv is
followed by BN + ReLU on the active sites. Height compression stacks conv_out's z layers into the BEV
channels (channel c * D + z, OpenPCDet's dense().view()).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerojd.models.parts.pillars import pillarize
from lerojd.ops.sparse_conv import (
    Rulebook,
    SparseBlock,
    SparseVolume,
    strided_rules,
    submanifold_rules,
)


def voxelize(points: Tensor, point_cloud_range: tuple[float, ...], voxel_size: tuple[float, float, float],
             max_points: int, max_voxels: int, radar_priority: bool, columns: tuple[int, ...]
             ) -> tuple[Tensor, Tensor]:
    """Mean VFE of a batch of points.

    points (N, 1 + 9) [sample index, common layout] radar frame -> (features (M, len(columns)) float32:
    the mean of each voxel's kept points, coords (M, 4) int64 (sample, z, y, x)), sorted by (sample, z, y, x).
    """
    vox = pillarize(points, point_cloud_range, voxel_size, max_points, max_voxels, radar_priority)
    first = torch.cumsum(vox.num_points, 0) - vox.num_points  # kept points are ordered by voxel, then slot
    # the voxel's z cell, computed as pillarize computes every point's cell
    lo = torch.tensor(point_cloud_range[2], dtype=vox.features.dtype, device=points.device)
    dz = torch.tensor(voxel_size[2], dtype=vox.features.dtype, device=points.device)
    z = torch.floor((vox.features[first, 2] - lo) / dz).long()
    coords = torch.stack([vox.coords[:, 0], z, vox.coords[:, 1], vox.coords[:, 2]], dim=1)
    feats = vox.features[:, list(columns)]
    if feats.shape[0] == 0:
        return feats.new_zeros((0, len(columns))), coords
    mean = torch.segment_reduce(feats, "mean", lengths=vox.num_points, unsafe=True)
    return mean, coords


class MeanVFE(nn.Module):
    """Stage 1: points -> voxels with their mean features. No parameters; the voxel limit follows `training`."""

    def __init__(self, point_cloud_range: tuple[float, ...], voxel_size: tuple[float, float, float], max_points: int,
                 max_voxels_train: int, max_voxels_eval: int, radar_priority: bool, columns: tuple[int, ...]):
        super().__init__()
        self.point_cloud_range, self.voxel_size = tuple(point_cloud_range), tuple(voxel_size)
        self.max_points, self.radar_priority, self.columns = max_points, radar_priority, tuple(columns)
        self.max_voxels_train, self.max_voxels_eval = max_voxels_train, max_voxels_eval
        self.out_channels = len(columns)

    def forward(self, points: Tensor) -> tuple[Tensor, Tensor]:
        """points (N, 10) -> features (M, C) float32, coords (M, 4) int64 (sample, z, y, x)."""
        limit = self.max_voxels_train if self.training else self.max_voxels_eval
        return voxelize(points, self.point_cloud_range, self.voxel_size, self.max_points, limit,
                        self.radar_priority, self.columns)


class VoxelBackbone8x(nn.Module):
    """Stage 2: voxels -> sparse volumes of levels 1..4 (strides 1, 2, 4, 8) and the z-compressed conv_out."""

    DOWN_PADDING = (1, 1, (0, 1, 1))  # of the strided convs opening levels 2, 3, 4 (OpenPCDet's VoxelBackBone8x)

    def __init__(self, in_channels: int, channels: tuple[int, int, int, int], subm_layers: tuple[int, int, int, int],
                 out_channels: int, bn_eps: float, bn_momentum: float):
        super().__init__()
        self.input_conv = SparseBlock(in_channels, channels[0], 3, bn_eps, bn_momentum)
        self.down = nn.ModuleList()  # the strided conv opening levels 2..4
        self.levels = nn.ModuleList()  # the submanifold blocks of levels 1..4
        c_prev = channels[0]
        for i, (c, n) in enumerate(zip(channels, subm_layers, strict=True)):
            if i > 0:
                self.down.append(SparseBlock(c_prev, c, 3, bn_eps, bn_momentum))
            self.levels.append(nn.ModuleList([SparseBlock(c, c, 3, bn_eps, bn_momentum) for _ in range(n)]))
            c_prev = c
        self.out_conv = SparseBlock(c_prev, out_channels, (3, 1, 1), bn_eps, bn_momentum)
        self.out_channels = out_channels
        self.level_channels = tuple(channels)

    def forward(self, x: SparseVolume) -> tuple[dict[int, SparseVolume], SparseVolume]:
        """Input voxels (features (M, C_in), coords, grid (Z, Y, X)) -> ({level: volume}, conv_out volume)."""
        levels = {}
        rules: Rulebook = submanifold_rules(x.coords, x.shape, 3)  # shared by every SubM conv of a level
        x = self.input_conv(x, rules)
        for i, blocks in enumerate(self.levels):
            if i > 0:
                x = self.down[i - 1](x, strided_rules(x.coords, x.shape, 3, 2, self.DOWN_PADDING[i - 1]))
                rules = submanifold_rules(x.coords, x.shape, 3)
            for block in blocks:
                x = block(x, rules)
            levels[i + 1] = x
        out = self.out_conv(x, strided_rules(x.coords, x.shape, (3, 1, 1), (2, 1, 1), 0))
        return levels, out


def height_compression(volume: SparseVolume) -> Tensor:
    """conv_out volume (features (N, C), grid (D, H, W)) -> BEV map (B, C * D, H, W), channel c * D + z, in
    channels-last memory format and, under autocast, already in the autocast dtype (as the PointPillars
    canvas: the first convolution would otherwise cast the whole, mostly empty, map)."""
    d, h, w = volume.shape
    feats = volume.features
    c, dev = feats.shape[1], feats.device.type
    dtype = torch.get_autocast_dtype(dev) if torch.is_autocast_enabled(dev) else feats.dtype
    canvas = feats.new_zeros((volume.batch_size, h * w, c, d), dtype=dtype)
    k = volume.coords
    canvas[k[:, 0], k[:, 2] * w + k[:, 3], :, k[:, 1]] = feats.to(dtype)
    return canvas.view(volume.batch_size, h, w, c * d).permute(0, 3, 1, 2)
