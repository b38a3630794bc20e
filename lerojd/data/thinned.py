"""Materialised datasets: the base (de-duplicated) lidar index set and one thinned index set per
(strategy, fraction), each built from its parent fraction by one halving step (the paper thins
iteratively by a factor of 2, Sec. 3.3), plus a manifest that describes it.

Per-frame randomness: each frame's draws come from the seed sequence (global seed, frame id, step), so a
frame's thinned set does not depend on which other frames are processed or in which order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from lerojd.data import thinout
from lerojd.data.calib import transform_points
from lerojd.data.dedup import CROP_FRAMES, base_indices
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar
from lerojd.errors import LerojdError
from lerojd.runtime.parallel import map_frames


def _base_frame(frame: str, root: Path, crop, crop_frame: str) -> tuple[np.ndarray, dict[str, int]]:
    layout = VodLayout(root)
    # the radar frame through the frame's own calibration (full precision), as the datasets move the lidar
    T = layout.calib(frame).T_radar_lidar if crop is not None and crop_frame == "radar" else None
    return base_indices(read_lidar(layout.lidar_bin(frame)), crop, T)


def build_base(root: Path, frames: list[str], crop, workers: int = 1,
               crop_frame: str = "radar") -> tuple[IndexSet, dict]:
    """Base index set over `frames` and its manifest body (counts per frame and in total).

    crop: (x_min, y_min, x_max, y_max) in `crop_frame` ("radar" or "lidar"), or None for no crop.
    """
    if crop_frame not in CROP_FRAMES:
        raise LerojdError(f"crop frame {crop_frame!r} is not one of {', '.join(CROP_FRAMES)}")
    results = map_frames(partial(_base_frame, root=Path(root), crop=crop, crop_frame=crop_frame), frames, workers,
                         desc="dedup")
    per_frame = {f: counts for f, (_, counts) in zip(frames, results, strict=True)}
    totals = {k: int(sum(c[k] for c in per_frame.values())) for k in ("raw", "cropped_out", "duplicates", "kept")}
    manifest = {"crop": None if crop is None else list(crop), "crop_frame": crop_frame, "totals": totals,
                "frames": per_frame}
    return IndexSet(frames, [idx for idx, _ in results]), manifest


@dataclass(frozen=True)
class ThinParams:
    """Everything that fixes one halving step (recorded in the manifest)."""

    strategy: str
    step: int  # 1 for 1 -> 1/2, k for 2^-(k-1) -> 2^-k
    seed: int
    voxel_size: float
    knn_radar_scans: int
    knn_empty_radar: str
    plugins: tuple[str, ...] = ()  # files registering strategies (thinout.load_plugin), loaded in every worker


def _thin_frame(job: tuple[str, np.ndarray, np.ndarray], root: Path, p: ThinParams):
    """One frame's halving: job = (frame id, its base rows, its parent's indices into them)."""
    frame, base_rows, parent_rows = job
    for plugin in p.plugins:  # a worker process may not have inherited the parent's registrations
        thinout.load_plugin(plugin)
    layout = VodLayout(root, radar_scans=p.knn_radar_scans)
    lidar_xyz = read_lidar(layout.lidar_bin(frame))[base_rows[parent_rows], :3]
    radar_xyz = None
    if thinout.REGISTRY[p.strategy].needs_radar:
        # radar through the calibrated transform into the lidar frame (the release used a fixed shift)
        radar = read_radar(layout.radar_bin(frame))[:, :3]
        radar_xyz = transform_points(layout.calib(frame).T_lidar_radar, radar).astype(np.float32)
    try:
        kept = thinout.halve(p.strategy, lidar_xyz, radar_xyz=radar_xyz, seed=(p.seed, int(frame)),
                             step=p.step, voxel_size=p.voxel_size, empty_radar=p.knn_empty_radar)
    except LerojdError as err:
        raise type(err)(f"frame {frame}: {err}") from None
    return parent_rows[kept], radar_xyz is not None and len(radar_xyz) == 0


def build_thinned(root: Path, base: IndexSet, parent: IndexSet | None, p: ThinParams,
                  workers: int = 1) -> tuple[IndexSet, dict]:
    """Halve every frame of `parent` (None = the full base cloud); indices point into the base rows."""
    frames = base.frames
    jobs = [(f, base[f], parent[f] if parent is not None else np.arange(len(base[f]))) for f in frames]
    fn = partial(_thin_frame, root=Path(root), p=p)
    results = map_frames(fn, jobs, workers, desc=f"thin {p.strategy} 1/{2 ** p.step}")
    kept = [k for k, _ in results]
    manifest = {
        "strategy": p.strategy, "denominator": 2 ** p.step, "fraction": math.ldexp(1.0, -p.step),
        "seed": p.seed, "voxel_size": p.voxel_size, "knn_radar_scans": p.knn_radar_scans,
        "knn_empty_radar": p.knn_empty_radar,
        "totals": {"before": int(sum(len(j[2]) for j in jobs)), "after": int(sum(len(k) for k in kept))},
        # knn frames without radar points, thinned by the knn_empty_radar policy instead
        "frames_without_radar": [f for f, (_, empty) in zip(frames, results, strict=True) if empty],
        "frames": {f: [len(j[2]), len(k)] for f, j, k in zip(frames, jobs, kept, strict=True)},
    }
    return IndexSet(frames, kept), manifest
