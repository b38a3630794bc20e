"""DSVT's partitions of sparse pillars, pure functions (docs/dsvt.md, section 1.3).

A partition first cuts the pillar grid into windows (optionally shifted), then cuts every window's pillars
into sets of exactly `set_size` slots. A window with n pillars gets ceil(n / set_size) sets; its pillars,
sorted in one of two orders (`Y_MAJOR`: by row y, then column x; `X_MAJOR`: by x, then y), are spread
evenly over the k = sets x set_size slots: slot j takes the pillar of rank floor(j * n / k). When n < k some
pillars fill several consecutive slots; the repeats are *padding* (masked as attention keys, their outputs
ignored). Every pillar therefore has exactly one non-padding slot in each partition, and every set lies in
one window and has at least one non-padding slot (its first). That is DSVT's Eq. 3, computed here with
integer arithmetic.

Coordinates are (sample, iy, ix) rows of the stage's grid; windows of (wx, wy) pillars; a shift (sx, sy)
moves the grid by (+sx, +sy) pillars before it is cut, so window (a, b) covers x in [a wx - sx, (a + 1) wx - sx).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

Y_MAJOR, X_MAJOR = 0, 1  # the two orders of a partition's sets (DSVT: the "y-axis" and "x-axis" sets)


@dataclass(frozen=True)
class Windows:
    """The window of each pillar: `window` (N,) int64 ids (equal id = same sample and window), `local` (N, 2)
    int64 (x, y) position inside the window, 0..wx-1 and 0..wy-1."""

    window: Tensor
    local: Tensor


@dataclass(frozen=True)
class SetPartition:
    """Sets of one partition in both orders.

    indices: (2, S, T) int64 pillar index of each slot (order Y_MAJOR, X_MAJOR; T = set_size).
    padding: (2, S, T) bool, True where the slot repeats the previous slot's pillar.
    slot_of_pillar: (2, N) int64 flat index (s * T + t) of each pillar's one non-padding slot.
    """

    indices: Tensor
    padding: Tensor
    slot_of_pillar: Tensor


def window_partition(coords: Tensor, grid: tuple[int, int], window: tuple[int, int],
                     shift: tuple[int, int]) -> Windows:
    """coords (N, 3) int64 (sample, iy, ix) on a grid of (nx, ny) pillars -> each pillar's window.

    window (wx, wy) pillars; shift (sx, sy) >= 0 pillars (module docstring).
    """
    nx, ny = grid
    wx, wy = window
    sx, sy = shift
    x, y = coords[:, 2] + sx, coords[:, 1] + sy
    per_x, per_y = (nx + sx) // wx + 1, (ny + sy) // wy + 1  # windows along x and y, enough for any shift
    window_id = (coords[:, 0] * per_x + x // wx) * per_y + y // wy
    return Windows(window=window_id, local=torch.stack([x % wx, y % wy], dim=1))


def set_partition(windows: Windows, window: tuple[int, int], set_size: int) -> SetPartition:
    """Cut every window's pillars into sets of `set_size` slots, in the Y_MAJOR and X_MAJOR orders."""
    device = windows.window.device
    n = windows.window.numel()
    wx, wy = window
    win, count = torch.unique(windows.window, return_inverse=True, return_counts=True)[1:]
    start = torch.cumsum(count, 0) - count  # first rank of each window in a window-major sort
    sets = (count + set_size - 1) // set_size  # ceil(n_w / set_size) sets per window
    set_window = torch.repeat_interleave(torch.arange(count.numel(), device=device), sets)  # (S,)
    set_rank = torch.arange(set_window.numel(), device=device) - torch.repeat_interleave(torch.cumsum(sets, 0)
                                                                                         - sets, sets)
    # slot j of set s in window w takes the pillar of rank floor(j' * n_w / k_w), j' = s_rank * T + j, k_w = sets T
    slot = set_rank[:, None] * set_size + torch.arange(set_size, device=device)  # (S, T)
    n_w, k_w = count[set_window][:, None], (sets[set_window] * set_size)[:, None]
    rank = start[set_window][:, None] + torch.div(slot * n_w, k_w, rounding_mode="floor")  # global rank (S, T)
    lx, ly = windows.local[:, 0], windows.local[:, 1]
    indices = []
    for inner in (ly * wx + lx, lx * wy + ly):  # Y_MAJOR, X_MAJOR position inside the window
        order = torch.sort(win * (wx * wy) + inner, stable=True).indices  # pillars window by window, in order
        indices.append(order[rank])
    indices = torch.stack(indices)  # (2, S, T)
    padding = torch.zeros_like(indices, dtype=torch.bool)
    padding[..., 1:] = indices[..., 1:] == indices[..., :-1]
    slot_of_pillar = torch.empty((2, n), dtype=torch.long, device=device)
    flat = torch.arange(indices[0].numel(), device=device)
    for o in (Y_MAJOR, X_MAJOR):
        real = ~padding[o].reshape(-1)
        slot_of_pillar[o, indices[o].reshape(-1)[real]] = flat[real]
    return SetPartition(indices=indices, padding=padding, slot_of_pillar=slot_of_pillar)


@dataclass(frozen=True)
class Pooling:
    """How a stage's pillars merge into the next stage's (DSVT's hybrid-window downsampling).

    target: (N,) int64 the coarse pillar each fine pillar goes into; position: (N,) int64 its place in the
    coarse pillar's sx * sy cells (x-major); coords: (M, 3) int64 (sample, iy, ix) of the coarse pillars, in
    (sample, iy, ix) order.
    """

    target: Tensor
    position: Tensor
    coords: Tensor


def pooling_index(coords: Tensor, grid: tuple[int, int], stride: tuple[int, int]) -> Pooling:
    """coords (N, 3) (sample, iy, ix) on a grid of (nx, ny) -> the coarse pillars of stride (sx, sy)."""
    nx, ny = grid
    sx, sy = stride
    cx, cy = coords[:, 2] // sx, coords[:, 1] // sy
    gx, gy = -(-nx // sx), -(-ny // sy)
    key = (coords[:, 0] * gy + cy) * gx + cx
    unique, target = torch.unique(key, return_inverse=True)
    coarse = torch.stack([unique // (gx * gy), (unique // gx) % gy, unique % gx], dim=1)
    position = (coords[:, 2] % sx) * sy + coords[:, 1] % sy
    return Pooling(target=target, position=position, coords=coarse)
