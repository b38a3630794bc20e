"""Voxel RoI pooling (Deng et al., Voxel R-CNN, AAAI 2021; docs/voxel_rcnn.md, section 4), in pure PyTorch.

Each RoI is divided into G x G x G sub-voxels; their centres are the grid points. For one feature level of
the 3D backbone (voxel size s * stride, active voxels with features) and one pooling group, every grid
point gathers the active voxels of a (2 r_z + 1) x (2 r_y + 1) x (2 r_x + 1) neighbourhood of its own voxel
whose centres lie within `radius` of it (the *voxel query*), at most `nsample` of them, taken in the
neighbourhood's z-major, then y, then x order (OpenPCDet's voxel_query kernel). The group's small
PointNet then aggregates them:

    f_i = BN(W_in v_i)  (per voxel, C -> c)     p_i = BN(W_pos (x_i - g))  (relative position, 3 -> c)
    pooled(g) = ReLU(BN(W_out max_i ReLU(f_i + p_i)))                       (c -> c_out)

Unfilled slots repeat the first neighbour found (as the kernel does); a grid point without neighbours
gets zero features and zero offsets before the position MLP. Neighbours are looked up in the level's
`lerojd.ops.sparse_conv.SiteIndex` (a dense table of small grids, binary search in the sorted keys of large
ones), all offsets of a chunk of queries at once; the first `nsample` hits in loop order are found with a
cumulative count. Offsets whose voxels cannot hold a centre within the radius of any point of the query's
voxel are skipped, which changes nothing.
"""

from __future__ import annotations

import itertools

import torch
from torch import Tensor, nn

from lerojd.ops.sparse_conv import SiteIndex, neighbour_rows


def rotate_z(points: Tensor, angle: Tensor) -> Tensor:
    """points (R, P, 3) rotated counter-clockwise about z by angle (R,) rad."""
    c, s = torch.cos(angle)[:, None], torch.sin(angle)[:, None]
    x, y = points[..., 0], points[..., 1]
    return torch.stack([x * c - y * s, x * s + y * c, points[..., 2]], dim=-1)


def roi_grid_points(rois: Tensor, grid_size: int) -> Tensor:
    """rois (R, 7) (x, y, z, l, w, h, yaw), m and rad -> grid points (R, G^3, 3) in the rois' frame.

    Point (i, j, k) (i slowest) sits at the centre of sub-voxel ((i + 0.5) / G - 0.5) * l along the box's
    length axis, likewise j along its width and k along its height, then turned by yaw and moved to the
    box centre.
    """
    g = torch.arange(grid_size, device=rois.device, dtype=rois.dtype)
    idx = torch.stack(torch.meshgrid(g, g, g, indexing="ij"), dim=-1).reshape(-1, 3)  # (G^3, 3)
    size = rois[:, None, 3:6]
    local = (idx[None] + 0.5) / grid_size * size - size / 2
    return rotate_z(local, rois[:, 6]) + rois[:, None, 0:3]


def query_offsets(query_range: tuple[int, int, int], radius: float,
                  level_voxel_size: tuple[float, float, float]) -> list[int]:
    """The neighbourhood offsets a query can use, as indices into the (2 r_z + 1) x (2 r_y + 1) x (2 r_x + 1)
    cube in the kernel's loop order (dz outer, dx inner), ascending.

    query_range (r_z, r_y, r_x) voxels; level_voxel_size (sx, sy, sz) in m. An offset is dropped when even
    the nearest point of the query's voxel is farther than `radius` from the offset voxel's centre
    (per axis at least (|d| - 1/2) voxel sizes), so no query could accept a voxel there.
    """
    rz, ry, rx = query_range
    sx, sy, sz = level_voxel_size
    keep = []
    cube = itertools.product(range(-rz, rz + 1), range(-ry, ry + 1), range(-rx, rx + 1))
    for i, (dz, dy, dx) in enumerate(cube):
        gap2 = sum((max(abs(d) - 0.5, 0.0) * s) ** 2 for d, s in ((dx, sx), (dy, sy), (dz, sz)))
        if gap2 <= radius * radius * (1 + 1e-6):
            keep.append(i)
    return keep


QUERY_CHUNK = 1 << 22  # (query, offset) pairs looked up at once


def voxel_query(query_xyz: Tensor, query_coords: Tensor, voxel_coords: Tensor, voxel_xyz: Tensor,
                shape: tuple[int, int, int], query_range: tuple[int, int, int], offsets: list[int], radius: float,
                nsample: int) -> tuple[Tensor, Tensor]:
    """Neighbour voxels of each query point.

    query_xyz (Q, 3) m; query_coords (Q, 4) int64 (sample, z, y, x) of the query's voxel at this level
    (may lie outside the grid); voxel_coords (N, 4) the level's active voxels, voxel_xyz (N, 3) their
    centres; shape (Z, Y, X) the level's grid; query_range (r_z, r_y, r_x) and the `query_offsets` to
    search. Returns idx (Q, nsample) int64 rows into the voxels (0 where the query found none) and empty
    (Q,) bool (no neighbour at all).
    """
    q, dev = query_xyz.shape[0], query_xyz.device
    index = SiteIndex(voxel_coords, shape)
    columns = torch.tensor(offsets, dtype=torch.long, device=dev)
    low, size = tuple(-r for r in query_range), tuple(2 * r + 1 for r in query_range)
    idx = torch.zeros((q, nsample), dtype=torch.long, device=dev)
    count = torch.zeros(q, dtype=torch.long, device=dev)
    step = max(1, QUERY_CHUNK // max(len(offsets), 1))
    for s in range(0, q, step):
        e = min(q, s + step)
        found = neighbour_rows(index, query_coords[s:e], low, size, columns)  # type: ignore[arg-type]
        d = voxel_xyz[found.clamp(min=0)] - query_xyz[s:e, None, :]
        ok = (found >= 0) & ((d * d).sum(dim=-1) <= radius * radius)  # (q, K), in the kernel's loop order
        rank = torch.cumsum(ok, dim=1) - 1
        take = ok & (rank < nsample)
        r, k = take.nonzero(as_tuple=True)
        idx[s + r, rank[r, k]] = found[r, k]
        count[s:e] = ok.sum(dim=1).clamp(max=nsample)
    empty = count == 0
    slot = torch.arange(nsample, device=dev)[None, :]
    idx = torch.where(slot < count[:, None], idx, idx[:, :1])  # unfilled slots repeat the first neighbour
    return idx, empty


class NeighborVoxelPool(nn.Module):
    """One pooling group: voxel query + the PointNet-like aggregation (module docstring).

    in_channels C of the level's voxel features; channels (c, c_out). Kaiming-normal weights and unit BN, as
    OpenPCDet's NeighborVoxelSAModuleMSG.
    """

    def __init__(self, in_channels: int, channels: tuple[int, int], query_range: tuple[int, int, int],
                 radius: float, nsample: int):
        super().__init__()
        c, c_out = channels
        self.query_range, self.radius, self.nsample = tuple(query_range), float(radius), int(nsample)
        self.lin_in = nn.Linear(in_channels, c, bias=False)
        self.norm_in = nn.BatchNorm1d(c)
        self.lin_pos = nn.Linear(3, c, bias=False)
        self.norm_pos = nn.BatchNorm1d(c)
        self.lin_out = nn.Linear(c, c_out, bias=False)
        self.norm_out = nn.BatchNorm1d(c_out)
        for lin in (self.lin_in, self.lin_pos, self.lin_out):
            nn.init.kaiming_normal_(lin.weight)  # fan-in mode, as for OpenPCDet's 1x1 convolutions
        self.out_channels = c_out

    def aggregate(self, features: Tensor, voxel_xyz: Tensor, query_xyz: Tensor, idx: Tensor, empty: Tensor) -> Tensor:
        """features (N, C), voxel_xyz (N, 3), query_xyz (Q, 3), idx (Q, S), empty (Q,) -> pooled (Q, c_out)."""
        f = self.norm_in(self.lin_in(features))  # per voxel, before grouping (cheaper, the same function)
        q, s = idx.shape
        keep = (~empty).to(f.dtype)[:, None, None]
        flat = idx.reshape(-1)
        grouped = f.index_select(0, flat).reshape(q, s, -1) * keep  # (Q, S, c); backward: one index_add
        rel = (voxel_xyz.index_select(0, flat).reshape(q, s, 3) - query_xyz[:, None, :]) * keep.to(voxel_xyz.dtype)
        pos = self.norm_pos(self.lin_pos(rel.to(f.dtype)).reshape(q * s, -1)).reshape(q, s, -1)
        pooled = torch.relu(grouped + pos).amax(dim=1)  # (Q, c)
        return torch.relu(self.norm_out(self.lin_out(pooled)))

    def forward(self, features: Tensor, voxel_coords: Tensor, voxel_xyz: Tensor, shape: tuple[int, int, int],
                level_voxel_size: tuple[float, float, float], query_xyz: Tensor, query_coords: Tensor) -> Tensor:
        """Level voxels (features (N, C), coords (N, 4), centres (N, 3), grid `shape`), query points
        (Q, 3) with their voxel coords (Q, 4) at this level -> pooled features (Q, c_out)."""
        offsets = query_offsets(self.query_range, self.radius, level_voxel_size)
        with torch.no_grad():
            idx, empty = voxel_query(query_xyz, query_coords, voxel_coords, voxel_xyz, shape, self.query_range,
                                     offsets, self.radius, self.nsample)
        return self.aggregate(features, voxel_xyz, query_xyz, idx, empty)


def voxel_centres(coords: Tensor, stride: int, voxel_size: tuple[float, ...], point_cloud_range: tuple[float, ...]
                  ) -> Tensor:
    """(N, 4) (sample, z, y, x) level coords -> (N, 3) float32 centres (x, y, z) in m:
    (index + 0.5) * voxel size * stride + range minimum (OpenPCDet's get_voxel_centers, nominal stride)."""
    xyz = coords[:, [3, 2, 1]].to(torch.float32) + 0.5
    size = torch.tensor(voxel_size, dtype=torch.float32, device=coords.device) * stride
    return xyz * size + torch.tensor(point_cloud_range[:3], dtype=torch.float32, device=coords.device)


def query_voxel_coords(points: Tensor, sample: Tensor, stride: int, voxel_size: tuple[float, ...],
                       point_cloud_range: tuple[float, ...]) -> Tensor:
    """Grid points (Q, 3) m of samples (Q,) -> (Q, 4) (sample, z, y, x) voxel coords at a level of `stride`:
    floor((p - min) / voxel size) // stride (OpenPCDet's roi_grid_coords)."""
    lo = torch.tensor(point_cloud_range[:3], dtype=points.dtype, device=points.device)
    size = torch.tensor(voxel_size, dtype=points.dtype, device=points.device)
    cell = torch.floor((points - lo) / size).long()
    cell = torch.div(cell, stride, rounding_mode="floor")
    return torch.cat([sample[:, None], cell[:, [2, 1, 0]]], dim=1)


def pooled_size(grid_size: int, channels: list[int]) -> int:
    """Length of one RoI's flattened pooled feature: G^3 grid points x the groups' summed channels."""
    return grid_size ** 3 * sum(channels)
