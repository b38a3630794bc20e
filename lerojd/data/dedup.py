"""Lidar de-duplication: VoD stores every lidar point twice (VoD issue #72); the paper removes exact
duplicates (Sec. 4.1) before any thin-out. Optionally the cloud is cropped first: by default in the radar
frame, the detector's frame, to its detection range (0 < x < 51.2, -25.6 < y < 25.6), or as the release's
`RemoveDoublePoints.py` does, in the lidar frame (0 < x < 52.2, -25.6 < y < 25.6), which drops lidar from
the far ~1.5 m of the radar-frame range (the radar sits ahead of the lidar).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lerojd.data.calib import transform_points

CROP_FRAMES = ("radar", "lidar")  # the frame the crop box is given in
DEFAULT_CROPS = {"radar": (0.0, -25.6, 51.2, 25.6),  # the detection range (config/models/pointpillars.yaml)
                 "lidar": (0.0, -25.6, 52.2, 25.6)}  # the release's RemoveDoublePoints.py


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


def base_indices(points: np.ndarray, crop: Sequence | None,
                 T_crop_lidar: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, int]]:
    """Rows of the raw lidar cloud that form the base cloud: cropped, then exact duplicates removed.

    points: raw lidar rows (N, >= 3), lidar frame. The crop box is in the frame `T_crop_lidar` (4x4, lidar
    -> crop frame, e.g. the frame's T_radar_lidar) maps to; None: the lidar frame.
    Returns (indices into `points`, counts {"raw", "cropped_out", "duplicates", "kept"}).
    """
    xyz = points[:, :3] if T_crop_lidar is None or crop is None else transform_points(T_crop_lidar, points[:, :3])
    inside = np.nonzero(crop_mask(xyz, crop))[0]
    kept = inside[unique_rows(points[inside])]
    counts = {"raw": len(points), "cropped_out": len(points) - len(inside),
              "duplicates": len(inside) - len(kept), "kept": len(kept)}
    return kept, counts
