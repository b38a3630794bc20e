"""Output shapes of (sparse) 3D convolutions, torch-free: a detector config computes its grid sizes from them
while it is checked, without loading torch (lerojd.models.registry)."""

from __future__ import annotations


def as_triple(v: int | tuple[int, ...]) -> tuple[int, int, int]:
    """A kernel size, stride or padding as (z, y, x)."""
    return (v, v, v) if isinstance(v, int) else tuple(v)  # type: ignore[return-value]


def conv_output_shape(shape: tuple[int, int, int], kernel_size, stride, padding) -> tuple[int, int, int]:
    """floor((n + 2 p - k) / s) + 1 per axis (torch.nn.Conv3d's output size)."""
    ks, st, pd = as_triple(kernel_size), as_triple(stride), as_triple(padding)
    return tuple((n + 2 * p - k) // s + 1 for n, k, s, p in zip(shape, ks, st, pd, strict=True))  # type: ignore
