"""The dynamic pillar VFE of DSVT-P (OpenPCDet's DynamicVoxelVFE with one voxel per column; docs/dsvt.md,
section 1.1).

Dynamic: every point inside the grid is used (no cap of pillars, and by default none of points per pillar),
so there are no padded slots and BatchNorm sees the real points only. An optional cap `max_points` keeps each
pillar's first points with radar points first (the paper's radar priority, as the PointPillars pillariser);
the `small` scale uses it to bound the cost of dense lidar pillars. Each point is decorated with its raw columns
(`vfe_features`), its offset from the mean of its pillar's points and its offset from the pillar's geometric
centre (x: ix dx + dx / 2 + xmin, y likewise, z: dz / 2 + zmin). Each PFN layer is Linear (no bias) ->
BatchNorm1d -> ReLU per point, then the max over the pillar; every layer but the last has half the width
and concatenates each point's output with its pillar's max, so the next layer sees both.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn

from lerojd.models.parts.pillars import pillarize


@dataclass(frozen=True)
class DynamicPillars:
    """Points grouped by pillar: `features` (Q, F) the kept points' common-layout features sorted by pillar,
    `counts` (M,) points per pillar, `coords` (M, 3) int64 (sample, iy, ix) in (sample, iy, ix) order."""

    features: Tensor
    counts: Tensor
    coords: Tensor


def dynamic_pillars(points: Tensor, point_cloud_range: tuple[float, ...], pillar_size: tuple[float, ...],
                    max_points: int = 0) -> DynamicPillars:
    """points (N, 1 + F) [sample index, common layout] radar frame -> the points inside the grid, by pillar.

    A point is inside when floor((p - min) / size) lies in the grid along x, y and z (the top edges are
    outside), as the pillariser of PointPillars decides. Within a pillar, radar points come first, then
    lidar points, each in input order; `max_points` > 0 keeps only the first that many of each pillar.
    """
    # the PointPillars pillariser with no pillar cap (and, for max_points 0, no point cap either)
    everything = max(1, points.shape[0])
    pillars = pillarize(points, point_cloud_range, pillar_size, max_points if max_points > 0 else everything,
                        max_pillars=everything, radar_priority=True)
    return DynamicPillars(features=pillars.features, counts=pillars.num_points, coords=pillars.coords)


class PFNLayer(nn.Module):
    """Linear (no bias) -> BatchNorm1d -> ReLU per point, max per pillar; non-last layers also return each
    point's output concatenated with its pillar's max."""

    def __init__(self, c_in: int, c_out: int, last: bool, bn_eps: float, bn_momentum: float):
        super().__init__()
        self.last = last
        width = c_out if last else c_out // 2
        self.linear = nn.Linear(c_in, width, bias=False)
        self.norm = nn.BatchNorm1d(width, eps=bn_eps, momentum=bn_momentum)

    def forward(self, x: Tensor, counts: Tensor) -> Tensor:
        """x (Q, c_in) points sorted by pillar, counts (M,) -> (M, c_out) if last, else (Q, c_out)."""
        y = torch.relu(self.norm(self.linear(x)))
        pillar_max = torch.segment_reduce(y, "max", lengths=counts, unsafe=True)
        if self.last:
            return pillar_max
        return torch.cat([y, torch.repeat_interleave(pillar_max, counts, dim=0)], dim=1)


class DynamicPillarVFE(nn.Module):
    """Points -> (pillar features (M, C), pillar coords (M, 3) (sample, iy, ix))."""

    def __init__(self, columns: tuple[int, ...], filters: tuple[int, ...], point_cloud_range: tuple[float, ...],
                 pillar_size: tuple[float, ...], bn_eps: float, bn_momentum: float, max_points: int = 0):
        super().__init__()
        self.max_points = max_points
        self.columns = list(columns)
        self.point_cloud_range = tuple(point_cloud_range)
        self.pillar_size = tuple(pillar_size)
        widths = [len(columns) + 6, *filters]
        self.layers = nn.ModuleList([PFNLayer(widths[i], widths[i + 1], i == len(filters) - 1, bn_eps, bn_momentum)
                                     for i in range(len(filters))])
        self.out_channels = filters[-1]

    def decorate(self, pillars: DynamicPillars) -> Tensor:
        """(Q, len(columns) + 6): raw columns, offset from the pillar mean, offset from the pillar centre."""
        xyz = pillars.features[:, :3]
        mean = torch.segment_reduce(xyz, "mean", lengths=pillars.counts, unsafe=True)
        c = torch.repeat_interleave(pillars.coords, pillars.counts, dim=0)
        dx, dy, dz = self.pillar_size
        r = self.point_cloud_range
        centre = torch.stack([c[:, 2].to(xyz.dtype) * dx + (dx / 2 + r[0]),
                              c[:, 1].to(xyz.dtype) * dy + (dy / 2 + r[1]),
                              torch.full_like(xyz[:, 2], dz / 2 + r[2])], dim=1)
        mean = torch.repeat_interleave(mean, pillars.counts, dim=0)
        return torch.cat([pillars.features[:, self.columns], xyz - mean, xyz - centre], dim=1)

    def forward(self, points: Tensor) -> tuple[Tensor, Tensor]:
        pillars = dynamic_pillars(points, self.point_cloud_range, self.pillar_size, self.max_points)
        x = self.decorate(pillars)
        for layer in self.layers:
            x = layer(x, pillars.counts)
        return x, pillars.coords
