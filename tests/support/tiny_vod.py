"""A tiny VoD layout written by hand for the dataset and training tests (independent of lerojd.data.synth).

Each frame holds 1-2 cars and a pedestrian on flat ground, lidar points on the objects and the ground
(lidar frame, with a few points behind the camera and outside its field of view), 5-scan radar points on
the objects (radar frame), per-sensor calib files and KITTI labels with projected 2D boxes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lerojd.data.boxes import box_corners, sensor_to_camera
from lerojd.data.calib import SensorCalib, project_to_image, transform_points
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import Labels, VodLayout, frame_id, write_frame_ids, write_labels
from tests.support.rig import P2, sensor_pose, write_sensor_files

GROUND_Z = -0.5  # ground height in the radar frame (m)


LIDAR = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([-0.3, 0.0, 0.3]), 0.0))
RADAR = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([2.2, 0.05, -0.6]), 0.02))
T_LIDAR_RADAR = np.linalg.inv(LIDAR.T_cam_sensor) @ RADAR.T_cam_sensor
T_RADAR_LIDAR = np.linalg.inv(T_LIDAR_RADAR)


def _surface_points(box: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """n points inside a radar-frame box (uniform), radar frame."""
    local = (rng.random((n, 3)) - 0.5) * box[3:6]
    c, s = np.cos(box[6]), np.sin(box[6])
    xy = local[:, :2] @ np.array([[c, s], [-s, c]])
    return np.column_stack([xy + box[:2], local[:, 2] + box[2]])


def frame_objects(rng: np.random.Generator) -> tuple[np.ndarray, list[str]]:
    """Radar-frame boxes (G, 7) and class names of one frame."""
    boxes, names = [], []
    for _ in range(int(rng.integers(1, 3))):
        boxes.append([rng.uniform(8, 25), rng.uniform(-5, 5), GROUND_Z + 0.78, 3.9, 1.6, 1.56,
                      rng.uniform(-np.pi, np.pi)])
        names.append("Car")
    boxes.append([rng.uniform(5, 15), rng.uniform(-3, 3), GROUND_Z + 0.87, 0.8, 0.6, 1.73,
                  rng.uniform(-3, 3)])
    names.append("Pedestrian")
    return np.array(boxes), names


def to_labels(boxes: np.ndarray, names: list[str], scores: np.ndarray | None = None) -> Labels:
    """Radar-frame boxes -> camera-frame KITTI labels with projected 2D boxes."""
    loc, dims, ry = sensor_to_camera(boxes, LIDAR.T_cam_sensor, T_RADAR_LIDAR)
    corners = transform_points(RADAR.T_cam_sensor, box_corners(boxes).reshape(-1, 3))
    uv, _ = project_to_image(corners, P2)
    uv = uv.reshape(len(boxes), 8, 2)
    bbox = np.column_stack([uv[..., 0].min(1), uv[..., 1].min(1), uv[..., 0].max(1), uv[..., 1].max(1)])
    n = len(boxes)
    return Labels(name=np.array(names, dtype=object), truncated=np.zeros(n),
                  occluded=np.zeros(n, dtype=np.int64),
                  alpha=np.zeros(n), bbox=bbox, dims_hwl=dims, loc=loc, ry=ry,
                  score=np.ones(n) if scores is None else scores)


def write_tiny_vod(root: Path, n_frames: int = 8, seed: int = 0, split=(4, 2, 2)) -> dict:
    """Write the layout and split files; returns paths and the radar-frame ground truth per frame."""
    rng = np.random.default_rng(seed)
    layout = VodLayout(root)
    frames = [frame_id(i) for i in range(n_frames)]
    truth = {}
    for frame in frames:
        boxes, names = frame_objects(rng)
        truth[frame] = (boxes, names)
        radar_xyz = np.concatenate([_surface_points(b, 12, rng) for b in boxes])
        lidar_xyz = np.concatenate([_surface_points(b, 150, rng) for b in boxes]
                                   + [np.column_stack([rng.uniform(-10, 40, 300), rng.uniform(-15, 15, 300),
                                                       np.full(300, GROUND_Z)])])
        lidar = np.column_stack([transform_points(T_LIDAR_RADAR, lidar_xyz), rng.random(len(lidar_xyz))])
        n = len(radar_xyz)
        radar = np.column_stack([radar_xyz, rng.normal(0, 5, n), rng.normal(0, 2, n), rng.normal(0, 1, n),
                                 -rng.integers(0, 5, n)])
        write_sensor_files(layout, frame, lidar, radar, LIDAR, RADAR)
        write_labels(layout.label(frame), to_labels(boxes, names), with_score=False)
    split_dir = Path(root) / "split"
    a, b, _ = split
    for name, ids in (("train", frames[:a]), ("val", frames[a:a + b]), ("test", frames[a + b:])):
        write_frame_ids(split_dir / f"{name}.txt", ids)
    base = IndexSet(frames, [np.arange(len(np.fromfile(layout.lidar_bin(f), "<f4")) // 4) for f in frames])
    base_path = Path(root) / "base.npz"
    base.save(base_path)
    return {"root": Path(root), "split_dir": split_dir, "base": base_path, "frames": frames, "truth": truth}
