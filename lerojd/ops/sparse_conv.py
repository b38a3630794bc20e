"""Sparse 3D convolution in pure PyTorch: submanifold and strided, on any device (docs/voxel_rcnn.md, section 2).

A sparse volume is a set of active sites (sample, z, y, x) with one feature row each. A convolution is a
*rulebook*: for every kernel offset, the (input row, output row) pairs it connects. Sites are found
without a dense feature grid: they are indexed by their linear key ((sample * Z + z) * Y + y) * X + x,
in a dense int32 table where the grid is small and by binary search in the sorted keys elsewhere
(`SiteIndex`), and the neighbour of every site at every kernel offset is looked up there.

- **Submanifold** (`submanifold_rules`): the output sites are the input sites; offset k links site o to
  the active site at o + k - centre (spconv's SubMConv3d, odd kernel). Sparsity does not grow with depth.
- **Strided** (`strided_rules`): output site o reads input site i = o * stride - padding + k (torch's
  conv3d, cross-correlation); an output site is active when any input site reaches it (spconv's
  SparseConv3d). Output size per axis: floor((n + 2 p - k) / s) + 1.

`sparse_conv` applies a rulebook: one gather of the input rows of all pairs, one matmul per kernel offset,
one scatter-add into the output rows; autograd differentiates it (gather <-> scatter-add). Only active
pairs are computed: in lidar-like volumes about a quarter of the K slots of a site hold a neighbour, which
made this faster on a CPU than one matmul over a zero-padded (M, K * C_in) neighbour matrix (measured,
docs/voxel_rcnn.md, section 2). The scatter-add is deterministic on the CPU; on CUDA it uses atomics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from lerojd.ops.shapes import as_triple, conv_output_shape


@dataclass(frozen=True)
class SparseVolume:
    """Active sites of a batch of 3D grids and their features.

    features: (N, C) float, one row per active site.
    coords: (N, 4) int64 (sample index, z, y, x), unique rows, sorted by `linear_keys`.
    shape: (Z, Y, X) size of the grid.
    batch_size: B, the number of samples (some may have no active site).
    """

    features: Tensor
    coords: Tensor
    shape: tuple[int, int, int]
    batch_size: int

    def with_features(self, features: Tensor) -> SparseVolume:
        return SparseVolume(features, self.coords, self.shape, self.batch_size)

    def dense(self) -> Tensor:
        """(B, C, Z, Y, X) dense tensor, zero at inactive sites (for tests and small grids)."""
        z, y, x = self.shape
        out = self.features.new_zeros((self.batch_size, z, y, x, self.features.shape[1]))
        c = self.coords
        out[c[:, 0], c[:, 1], c[:, 2], c[:, 3]] = self.features
        return out.permute(0, 4, 1, 2, 3)


@dataclass(frozen=True)
class Rulebook:
    """The pairs a convolution connects, grouped by kernel offset.

    in_rows, out_rows: (P,) int64 input and output rows of all pairs, offset-major, offsets in
        z-major order (a conv3d weight's (kD, kH, kW) flattened).
    counts: pairs per kernel offset (K Python ints, sum P).
    out_coords: (M, 4) int64 output sites (sorted by key); out_shape: the output grid (Z, Y, X).
    centre: for a submanifold rulebook, the kernel offset linking every site to itself; its pairs are not
        listed (counts[centre] = 0) but applied as one dense product. None for strided rulebooks.
    """

    in_rows: Tensor
    out_rows: Tensor
    counts: tuple[int, ...]
    out_coords: Tensor
    out_shape: tuple[int, int, int]
    centre: int | None = None


def linear_keys(coords: Tensor, shape: tuple[int, int, int]) -> Tensor:
    """(N, 4) (sample, z, y, x) -> (N,) int64 keys ((sample * Z + z) * Y + y) * X + x, ordered as the rows."""
    z, y, x = shape
    return ((coords[:, 0] * z + coords[:, 1]) * y + coords[:, 2]) * x + coords[:, 3]


DENSE_INDEX_MAX = 1 << 24  # grids up to this many sites (B * Z * Y * X) are indexed by a dense table


class SiteIndex:
    """Row of an active site from its coordinates: a dense int32 table of the grid where it is small
    (<= DENSE_INDEX_MAX sites: one gather per query), else the sorted linear keys and a binary search."""

    def __init__(self, coords: Tensor, shape: tuple[int, int, int]):
        """coords (N, 4) int64 unique (sample, z, y, x) of the active sites, shape (Z, Y, X)."""
        self.shape = tuple(shape)
        keys = linear_keys(coords, self.shape)
        size = (int(coords[:, 0].max()) + 1 if coords.shape[0] else 1) * math.prod(self.shape)
        self.table = None
        if size <= DENSE_INDEX_MAX:
            self.table = torch.full((size,), -1, dtype=torch.int32, device=coords.device)
            self.table[keys] = torch.arange(keys.numel(), dtype=torch.int32, device=coords.device)
        else:
            self.keys_sorted, self.order = torch.sort(keys)

    def rows(self, keys: Tensor) -> Tensor:
        """Linear keys (...,) of sites inside the grid (any sample) -> rows (...,) int64, -1 if inactive."""
        if self.table is not None:  # the table spans samples 0..max present: keys beyond it are inactive
            known = keys < self.table.numel()
            rows = self.table[torch.where(known, keys, torch.zeros_like(keys))].long()
            return torch.where(known, rows, torch.full_like(rows, -1))
        if self.keys_sorted.numel() == 0:
            return torch.full_like(keys, -1)
        pos = torch.searchsorted(self.keys_sorted, keys).clamp(max=self.keys_sorted.numel() - 1)
        return torch.where(self.keys_sorted[pos] == keys, self.order[pos], torch.full_like(keys, -1))


def neighbour_rows(index: SiteIndex, coords: Tensor, low: tuple[int, int, int], size: tuple[int, int, int],
                   columns: Tensor | None = None) -> Tensor:
    """Rows (N, K) of the active sites at coords[:, 1:] + offset (-1 where outside the grid or inactive).

    The offsets are the cube low[a] .. low[a] + size[a] - 1 per axis (z, y, x), in z-major order, or the
    `columns` (K,) of that order. coords (N, 4) (sample, z, y, x) may lie outside the grid. Inside-grid tests
    are per axis and the neighbour's key is the site's key plus the offset's constant key shift, which keeps
    the (N, K) work to a few passes.
    """
    dev = coords.device
    z, y, x = index.shape
    per_axis = [torch.arange(lo, lo + n, device=dev) for lo, n in zip(low, size, strict=True)]
    ok = [((coords[:, 1 + a, None] + d) >= 0) & ((coords[:, 1 + a, None] + d) < index.shape[a])
          for a, d in enumerate(per_axis)]
    inside = ok[0][:, :, None, None] & ok[1][:, None, :, None] & ok[2][:, None, None, :]
    inside = inside.reshape(coords.shape[0], math.prod(size))
    shift = ((per_axis[0][:, None, None] * y + per_axis[1][None, :, None]) * x + per_axis[2][None, None, :]).reshape(-1)
    if columns is not None:
        inside, shift = inside[:, columns], shift[columns]
    keys = linear_keys(coords, index.shape)[:, None] + shift
    rows = index.rows(torch.where(inside, keys, torch.zeros_like(keys)))
    return torch.where(inside, rows, torch.full_like(rows, -1))


def submanifold_rules(coords: Tensor, shape: tuple[int, int, int], kernel_size: int | tuple[int, int, int]
                      ) -> Rulebook:
    """Rulebook of a submanifold convolution (odd kernel, output sites = input sites).

    coords (N, 4) int64 unique (sample, z, y, x); shape (Z, Y, X). Offset k links output row o to the
    active input row at coords[o] + k - (kernel - 1) / 2 (none where that site is outside the grid or
    inactive). Offsets d and -d link the same site pairs the other way round, so only the first half of the
    kernel is searched; the centre links every site to itself (`Rulebook.centre`).
    """
    ks = as_triple(kernel_size)
    if any(k % 2 == 0 for k in ks):
        raise ValueError(f"submanifold convolution needs an odd kernel, got {ks}")
    k_all = math.prod(ks)
    half = k_all // 2  # offset index `half` is the centre, offset K - 1 - j is minus offset j
    low = tuple(-(k // 2) for k in ks)
    found = neighbour_rows(SiteIndex(coords, shape), coords, low, ks, torch.arange(half, device=coords.device))
    hit = (found >= 0).T  # (half, N): offset-major
    k_first, out_first = hit.nonzero(as_tuple=True)
    in_first = found.T[k_first, out_first]
    counts_first = [int(c) for c in hit.sum(dim=1)]
    # offset -d (index K - 1 - j) links the pairs of offset d (index j) with input and output swapped
    mirror = torch.argsort(k_all - 1 - k_first, stable=True)
    in_rows = torch.cat([in_first, out_first[mirror]])
    out_rows = torch.cat([out_first, in_first[mirror]])
    counts = (*counts_first, 0, *counts_first[::-1])
    return Rulebook(in_rows, out_rows, counts, coords, tuple(shape), centre=half)  # type: ignore[arg-type]


def strided_rules(coords: Tensor, shape: tuple[int, int, int], kernel_size, stride, padding) -> Rulebook:
    """Rulebook of a (strided) sparse convolution with conv3d's geometry.

    Input site i reaches output site o through kernel position k when o * stride - padding + k = i;
    the output sites are every o reached by some active input site and inside the output grid.
    """
    ks, st, pd = as_triple(kernel_size), as_triple(stride), as_triple(padding)
    out_shape = conv_output_shape(shape, ks, st, pd)
    if min(out_shape) < 1:
        raise ValueError(f"sparse convolution: grid {shape} is too small for kernel {ks}, stride {st}, "
                         f"padding {pd} (output {out_shape})")
    # per axis: kernel position k reaches output o = (i + p - k) / s of input coordinate i when integral
    per_axis = []
    for a in range(3):
        num = coords[:, 1 + a, None] + pd[a] - torch.arange(ks[a], device=coords.device)  # (N, k_a)
        o = torch.div(num, st[a], rounding_mode="floor")
        per_axis.append((o, (num == o * st[a]) & (o >= 0) & (o < out_shape[a])))
    (oz, okz), (oy, oky), (ox, okx) = per_axis
    ok = okz[:, :, None, None] & oky[:, None, :, None] & okx[:, None, None, :]  # (N, kz, ky, kx)
    k_idx, in_rows = ok.reshape(ok.shape[0], math.prod(ks)).T.nonzero(as_tuple=True)  # offset-major pairs
    kz, ky, kx = k_idx // (ks[1] * ks[2]), (k_idx // ks[2]) % ks[1], k_idx % ks[2]
    z, y, x = out_shape
    keys = ((coords[in_rows, 0] * z + oz[in_rows, kz]) * y + oy[in_rows, ky]) * x + ox[in_rows, kx]
    uniq, out_rows = torch.unique(keys, sorted=True, return_inverse=True)
    out_coords = torch.stack([uniq // (z * y * x), (uniq // (y * x)) % z, (uniq // x) % y, uniq % x], dim=1)
    counts = tuple(int(c) for c in torch.bincount(k_idx, minlength=math.prod(ks)))
    return Rulebook(in_rows, out_rows, counts, out_coords, out_shape)


def sparse_conv(features: Tensor, rules: Rulebook, weight: Tensor) -> Tensor:
    """Apply a rulebook: features (N, C_in), weight (K, C_in, C_out) -> (M, C_out), M = len(rules.out_coords),
    out[o] = sum over the pairs (i, o, k) of features[i] @ weight[k].

    Under autocast the matmuls (and so the output) run in the autocast dtype.
    """
    gathered = features.index_select(0, rules.in_rows)
    parts = [chunk @ weight[k] for k, chunk in enumerate(gathered.split(rules.counts)) if rules.counts[k]]
    n_out = rules.out_coords.shape[0]
    if rules.centre is not None:  # every site with itself: one dense product, the start of the sum
        out = features @ weight[rules.centre]
    else:
        out = (parts[0] if parts else features).new_zeros((n_out, weight.shape[2]))
        if not parts:
            return out
    return out.index_add(0, rules.out_rows, torch.cat(parts)) if parts else out


class SparseConv3d(nn.Module):
    """A sparse convolution layer without bias (BN follows); weight (K, C_in, C_out), K = prod(kernel).

    Initialised as torch's Conv3d (Kaiming-uniform over fan-in = C_in * K). `weight_as_conv3d` gives the
    equivalent dense (C_out, C_in, kD, kH, kW) weight, for tests against torch.nn.functional.conv3d.
    """

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int | tuple[int, int, int]):
        super().__init__()
        self.kernel_size = as_triple(kernel_size)
        k = math.prod(self.kernel_size)
        self.weight = nn.Parameter(torch.empty(k, in_channels, out_channels))
        bound = 1.0 / math.sqrt(in_channels * k)  # kaiming_uniform_(a=sqrt(5)) of a conv: U(-1/sqrt(fan_in), ...)
        nn.init.uniform_(self.weight, -bound, bound)

    def weight_as_conv3d(self) -> Tensor:
        """The weight as torch's conv3d takes it, (C_out, C_in, kD, kH, kW)."""
        c_in, c_out = self.weight.shape[1:]
        return self.weight.permute(2, 1, 0).reshape(c_out, c_in, *self.kernel_size)

    def weight_as_conv3d_grad(self) -> Tensor:
        """The weight's gradient in the layout of `weight_as_conv3d`."""
        c_in, c_out = self.weight.shape[1:]
        return self.weight.grad.permute(2, 1, 0).reshape(c_out, c_in, *self.kernel_size)

    def forward(self, x: SparseVolume, rules: Rulebook) -> SparseVolume:
        return SparseVolume(sparse_conv(x.features, rules, self.weight), rules.out_coords, rules.out_shape,
                            x.batch_size)


class SparseBlock(nn.Module):
    """Sparse conv + BatchNorm1d + ReLU on the active sites (spconv's SubMConv3d / SparseConv3d blocks)."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size, bn_eps: float, bn_momentum: float):
        super().__init__()
        self.conv = SparseConv3d(in_channels, out_channels, kernel_size)
        self.norm = nn.BatchNorm1d(out_channels, eps=bn_eps, momentum=bn_momentum)

    def forward(self, x: SparseVolume, rules: Rulebook) -> SparseVolume:
        y = self.conv(x, rules)
        return y.with_features(torch.relu(self.norm(y.features)))
