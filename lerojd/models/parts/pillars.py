"""Pillarisation in pure torch, with radar-prioritised sampling for mixed radar + lidar clouds.

Semantics follow the spconv / second.pytorch voxeliser (docs/pointpillars.md, section 1.1): points
are taken in order, the first point in a new cell creates a pillar, new cells beyond `max_pillars` are
dropped, and each pillar keeps its first `max_points` points. A point is dropped if floor((p - min) / size)
falls outside the grid along any axis (x, y and z; the top edge is outside).

Radar priority (paper Sec. 3.2, after Nobis et al.): the processing order is all radar points of a frame
in input order, then all lidar points in input order, so radar points fill a pillar first and lidar
points take the remaining slots. The sensor is read from the explicit `is_radar` column, and every point
is placed at most once (the release inferred the sensor from zero columns and inserted current-scan radar
points twice, docs/deviations.md, section 1.3). When a frame has more than `max_pillars` non-empty
pillars, the first ones to occur in that order are kept, so the pillars holding radar points survive.

The result stays sparse (each kept point with its pillar and slot): the VFE computes on the Q kept points
instead of the M x P padded slots, which is exact (see `vfe`); `Pillars.dense()` gives the padded
(M, P, F) tensor of the voxeliser (floor -> linear key -> unique -> stable rank -> keep < P -> scatter).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from lerojd.data.features import COLUMN


@dataclass(frozen=True)
class Pillars:
    """Points grouped into pillars: M non-empty pillars over the batch, Q kept points (each exactly once).

    features: (Q, F) float32, the kept points' features in the common layout (F = 9), radar frame.
    pillar: (Q,) int64, the pillar of each kept point, 0..M-1.
    slot: (Q,) int64, the point's slot in its pillar, 0..P-1 (processing order: radar first if prioritised).
    num_points: (M,) int64, points kept per pillar, 1..P.
    coords: (M, 3) int64, (sample index, iy, ix): pillar row along y and column along x.
    max_points: P, the pillar capacity.
    """

    features: Tensor
    pillar: Tensor
    slot: Tensor
    num_points: Tensor
    coords: Tensor
    max_points: int

    def dense(self) -> Tensor:
        """(M, P, F) zero-padded point tensor (the layout of the spconv voxeliser)."""
        out = self.features.new_zeros((self.num_points.numel(), self.max_points, self.features.shape[1]))
        out[self.pillar, self.slot] = self.features
        return out


def pillarize(points: Tensor, point_cloud_range: tuple[float, ...], pillar_size: tuple[float, float, float],
              max_points: int, max_pillars: int, radar_priority: bool = True) -> Pillars:
    """Group a batch of points into pillars.

    Args:
        points: (N, 1 + F) float32, column 0 the sample index, then the common layout
            (x y z rcs v_r v_r_comp time intensity is_radar) in the radar frame, m.
        point_cloud_range: (xmin, ymin, zmin, xmax, ymax, zmax) in m.
        pillar_size: (dx, dy, dz) in m; dz spans the z range (one pillar per column).
        max_points: points kept per pillar (P).
        max_pillars: pillars kept per sample, in order of first occurrence.
        radar_priority: radar points (is_radar = 1) before lidar points within a sample.
    Returns:
        `Pillars`; pillars ordered by sample, then row (iy), then column (ix); kept points ordered by
        pillar, then slot.
    """
    device = points.device
    feats = points[:, 1:]
    lo = torch.tensor(point_cloud_range[:3], dtype=feats.dtype, device=device)
    size = torch.tensor(pillar_size, dtype=feats.dtype, device=device)
    grid = [int(round((point_cloud_range[i + 3] - point_cloud_range[i]) / pillar_size[i])) for i in range(3)]
    nx, ny, nz = grid

    # 1. cell of each point; points outside the grid (x, y, z) are dropped
    n_in = points.shape[0]
    cell = torch.floor((feats[:, :3] - lo) / size).long()
    inside = ((cell >= 0) & (cell < torch.tensor(grid, device=device))).all(dim=1)
    key = ((points[:, 0].long() * nz + cell[:, 2]) * ny + cell[:, 1]) * nx + cell[:, 0]  # pillar key, sample-major
    lidar = (feats[:, COLUMN["is_radar"]] < 0.5).long() if radar_priority else torch.zeros_like(key)

    # 2. one sort: by pillar, then radar before lidar, then input order (keys stay far below 2^63). The sorted
    #    values themselves hold key, sensor and input index, so nothing is gathered through the permutation.
    position = torch.arange(n_in, device=device)
    ordered = torch.sort(((key * 2 + lidar) * n_in + position)[inside]).values
    idx = ordered % n_in
    lidar = (ordered // n_in) % 2
    key = ordered // (2 * n_in)
    pillar_key, counts = torch.unique_consecutive(key, return_counts=True)
    starts = torch.cumsum(counts, 0) - counts
    pid = torch.repeat_interleave(torch.arange(pillar_key.numel(), device=device), counts)
    slot = torch.arange(key.numel(), device=device) - starts[pid]

    # 3. at most `max_pillars` per sample, the first ones to occur in the processing order
    #    (sample, radar before lidar, input order), as the sequential voxeliser would keep them
    pillar_sample = pillar_key // (nz * ny * nx)
    keep_pillar = torch.ones_like(pillar_key, dtype=torch.bool)
    per_sample = torch.unique_consecutive(pillar_sample, return_counts=True)[1]  # pillar keys are sample-major
    if pillar_key.numel() and int(per_sample.max()) > max_pillars:
        first_idx = idx[starts]  # each pillar's first point in its own order: radar first, then input order
        first = (pillar_sample * 2 + lidar[starts]) * n_in + first_idx  # its processing position
        by_first = torch.sort(first).indices  # sample-major, because the sample leads the position key
        rank_sorted = torch.arange(by_first.numel(), device=device) - torch.repeat_interleave(
            torch.cumsum(per_sample, 0) - per_sample, per_sample)
        keep_pillar[by_first] = rank_sorted < max_pillars
    remap = torch.cumsum(keep_pillar.long(), 0) - 1  # pillar id -> kept pillar id

    # 4. kept points (slot < max_points) with their pillar and slot; `Pillars.dense` gives (M, P, F)
    keep = keep_pillar[pid] & (slot < max_points)
    kept_key = pillar_key[keep_pillar]
    coords = torch.stack([kept_key // (nz * ny * nx), (kept_key // nx) % ny, kept_key % nx], dim=1)
    return Pillars(features=feats[idx[keep]], pillar=remap[pid[keep]], slot=slot[keep],
                   num_points=counts[keep_pillar].clamp(max=max_points), coords=coords, max_points=max_points)


class Pillarizer(torch.nn.Module):
    """Stage 1: points -> pillars. No parameters; `max_pillars` follows `self.training` (train vs eval)."""

    def __init__(self, point_cloud_range: tuple[float, ...], pillar_size: tuple[float, float, float],
                 max_points: int, max_pillars_train: int, max_pillars_eval: int, radar_priority: bool):
        super().__init__()
        self.point_cloud_range = tuple(point_cloud_range)
        self.pillar_size = tuple(pillar_size)
        self.max_points = max_points
        self.max_pillars_train = max_pillars_train
        self.max_pillars_eval = max_pillars_eval
        self.radar_priority = radar_priority

    def forward(self, points: Tensor) -> Pillars:
        """points (N, 1 + 9) [sample index, common layout] -> Pillars (Q kept points in M pillars)."""
        max_pillars = self.max_pillars_train if self.training else self.max_pillars_eval
        return pillarize(points, self.point_cloud_range, self.pillar_size, self.max_points, max_pillars,
                         self.radar_priority)
