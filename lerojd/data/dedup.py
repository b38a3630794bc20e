"""Lidar de-duplication: VoD stores every lidar point twice (VoD issue #72); the paper removes exact
duplicates (Sec. 4.1) before any thin-out. Optionally the cloud is cropped to the radar's view first,
as the release's `RemoveDoublePoints.py` does (lidar frame, 0 < x < 52.2, -25.6 < y < 25.6).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def unique_rows(points: np.ndarray) -> np.ndarray:
    """Indices of the first occurrence of every distinct row (exact match on all columns), in file order.

    Unlike the release's `np.unique(points, axis=0)`, the kept points keep their file order instead of
    being sorted by x; which copy of a duplicate is kept does not matter (they are identical).
    """
    points = np.ascontiguousarray(points)
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    # one opaque byte string per row makes np.unique an exact all-column match (-0.0 vs 0.0 stay distinct,
    # as they are in the file)
    rows = points.view(np.dtype((np.void, points.dtype.itemsize * points.shape[1]))).ravel()
    _, first = np.unique(rows, return_index=True)
    return np.sort(first).astype(np.int64)


def crop_mask(xyz: np.ndarray, crop: Sequence | None) -> np.ndarray:
    """Bool (N,): x_min < x < x_max and y_min < y < y_max; crop = (x_min, y_min, x_max, y_max)."""
    if crop is None:
        return np.ones(len(xyz), dtype=bool)
    x_min, y_min, x_max, y_max = crop
    return (xyz[:, 0] > x_min) & (xyz[:, 0] < x_max) & (xyz[:, 1] > y_min) & (xyz[:, 1] < y_max)


def base_indices(points: np.ndarray, crop: Sequence | None) -> tuple[np.ndarray, dict[str, int]]:
    """Rows of the raw lidar cloud that form the base cloud: cropped, then exact duplicates removed.

    Returns (indices into `points`, counts {"raw", "cropped_out", "duplicates", "kept"}).
    """
    inside = np.nonzero(crop_mask(points[:, :3], crop))[0]
    kept = inside[unique_rows(points[inside])]
    counts = {"raw": len(points), "cropped_out": len(points) - len(inside),
              "duplicates": len(inside) - len(kept), "kept": len(kept)}
    return kept, counts
