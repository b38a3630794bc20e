"""PillarVFE: per-point decoration and the pillar feature net (docs/pointpillars.md, section 1.2).

Each point of a pillar is decorated with [raw features (configurable columns), cluster offset (3),
pillar-centre offset (3)]; padded slots are zero. One PFN layer (Linear without bias, BatchNorm1d,
ReLU, max over the pillar's P slots) gives one feature vector per pillar. As in OpenPCDet, padded slots
are not masked again after BatchNorm/ReLU: they enter the BN statistics as zero rows and ReLU(BN(0))
enters the max of every pillar with fewer than P points.

That dense computation over M x P slots is reproduced exactly on the Q kept points only: a zero row has
Linear output 0, so the BN batch mean and variance over the M * P rows follow from sums over the real
rows and the count M * P, and every padded slot has the same per-channel value ReLU(BN(0)). Lidar pillars
are mostly far from full, so this is several times cheaper; `tests/models/test_vfe.py` checks it against
the dense reference `dense_pfn`.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerojd.models.parts.pillars import Pillars


def decorate(pillars: Pillars, columns: tuple[int, ...], point_cloud_range: tuple[float, ...],
             pillar_size: tuple[float, float, float]) -> Tensor:
    """PFN input of each kept point, (Q, len(columns) + 6).

    Raw columns, then xyz minus the mean of the pillar's kept points, then xyz minus the pillar's geometric
    centre (x: ix * dx + dx / 2 + xmin; y likewise; z: dz / 2 + zmin), all in m, radar frame.
    """
    xyz = pillars.features[:, :3]
    m = pillars.num_points.numel()
    padded = xyz.new_zeros((m, pillars.max_points, 3))
    padded[pillars.pillar, pillars.slot] = xyz  # a sum over slots: deterministic on CUDA, unlike atomics
    mean = padded.sum(dim=1) / pillars.num_points.clamp(min=1).to(xyz.dtype)[:, None]
    dx, dy, dz = pillar_size
    c = pillars.coords[pillars.pillar]
    centre = torch.stack([c[:, 2].to(xyz.dtype) * dx + (dx / 2 + point_cloud_range[0]),
                          c[:, 1].to(xyz.dtype) * dy + (dy / 2 + point_cloud_range[1]),
                          torch.full_like(xyz[:, 2], dz / 2 + point_cloud_range[2])], dim=1)
    return torch.cat([pillars.features[:, list(columns)], xyz - mean[pillars.pillar], xyz - centre], dim=1)


def dense_pfn(x: Tensor, num_points: Tensor, linear: nn.Linear, norm: nn.BatchNorm1d) -> Tensor:
    """Reference PFN on the padded layout: x (M, P, C_in) decorated (padded slots zero) -> (M, C).

    The OpenPCDet formulation; `PillarVFE` computes the same on the kept points only.
    """
    mask = torch.arange(x.shape[1], device=x.device)[None, :] < num_points[:, None]
    x = x * mask[..., None].to(x.dtype)
    m, p, _ = x.shape
    y = norm(linear(x).reshape(m * p, -1)).reshape(m, p, -1)
    return torch.relu(y).max(dim=1).values


class PillarVFE(nn.Module):
    """Stage 2: pillars -> one feature vector per pillar (the padded PFN, computed on kept points)."""

    def __init__(self, columns: tuple[int, ...], channels: int, point_cloud_range: tuple[float, ...],
                 pillar_size: tuple[float, float, float], bn_eps: float, bn_momentum: float):
        super().__init__()
        self.columns = tuple(columns)
        self.point_cloud_range = tuple(point_cloud_range)
        self.pillar_size = tuple(pillar_size)
        self.linear = nn.Linear(len(columns) + 6, channels, bias=False)
        self.norm = nn.BatchNorm1d(channels, eps=bn_eps, momentum=bn_momentum)
        self.out_channels = channels

    def _batch_stats(self, y: Tensor, n_rows: int) -> tuple[Tensor, Tensor]:
        """Mean and biased variance over n_rows rows of which y (Q, C) are the non-zero ones; updates the
        running statistics as BatchNorm1d does (unbiased variance, momentum)."""
        mean = y.sum(dim=0) / n_rows
        var = (((y - mean) ** 2).sum(dim=0) + (n_rows - y.shape[0]) * mean ** 2) / n_rows
        if self.norm.track_running_stats:
            with torch.no_grad():
                self.norm.num_batches_tracked.add_(1)
                mom = self.norm.momentum  # None: a cumulative average, as BatchNorm1d
                mom = 1.0 / float(self.norm.num_batches_tracked) if mom is None else mom
                self.norm.running_mean.mul_(1 - mom).add_(mom * mean)
                self.norm.running_var.mul_(1 - mom).add_(mom * var * n_rows / max(n_rows - 1, 1))
        return mean, var

    def forward(self, pillars: Pillars) -> Tensor:
        """Pillars (Q kept points in M pillars of capacity P) -> pillar features (M, C)."""
        m, p = pillars.num_points.numel(), pillars.max_points
        y = self.linear(decorate(pillars, self.columns, self.point_cloud_range, self.pillar_size))  # (Q, C)
        if self.training and m * p > 1:
            mean, var = self._batch_stats(y, m * p)
        else:
            mean, var = self.norm.running_mean, self.norm.running_var
        scale = self.norm.weight * torch.rsqrt(var + self.norm.eps)
        shift = self.norm.bias - mean * scale
        point_out = torch.relu(y * scale + shift)  # (Q, C)
        pad_out = torch.relu(shift)  # ReLU(BN(0)): the value of every padded slot
        not_full = (pillars.num_points < p)[:, None].to(y.dtype)
        # kept points are ordered by pillar, so the max over each pillar's points is a segment reduction
        # (several times cheaper than a scatter, forward and backward); every pillar holds >= 1 point
        point_max = torch.segment_reduce(point_out, "max", lengths=pillars.num_points, unsafe=True)
        return torch.maximum(point_max, pad_out[None, :] * not_full)  # ReLU >= 0: 0 is neutral for full pillars

