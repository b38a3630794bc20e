"""The hand-built VoD-like sensor rig the test fixtures share (independent of lerojd.data.synth)."""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import SensorCalib, format_calib
from lerojd.data.vod import VodLayout, write_points

AXES = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])  # sensor (x fwd, y left, z up) -> camera axes
P2 = np.array([[1495.47, 0.0, 961.27, 0.0], [0.0, 1495.47, 624.90, 0.0], [0.0, 0.0, 1.0, 0.0]])  # VoD-like intrinsics


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def sensor_pose(position: np.ndarray, yaw: float) -> np.ndarray:
    """4x4 sensor -> camera of a sensor at `position` (sensor axes, m from the camera), yawed by `yaw` (rad)."""
    T = np.eye(4)
    T[:3, :3] = AXES @ rot_z(yaw)
    T[:3, 3] = AXES @ position
    return T


def write_sensor_files(layout: VodLayout, frame: str, lidar: np.ndarray, radar: np.ndarray, lidar_calib: SensorCalib,
                       radar_calib: SensorCalib) -> None:
    """A frame's lidar cloud, 5-scan radar cloud (column 6: scan offset, 0 the newest), its single-scan subset,
    and the calib files of the three, as VoD lays them out."""
    write_points(layout.lidar_bin(frame), lidar)
    write_points(layout.radar_bin(frame), radar)
    write_points(layout.radar_bin(frame, scans=1), radar[radar[:, 6] == 0])
    for path, calib in ((layout.lidar_calib(frame), lidar_calib), (layout.radar_calib(frame), radar_calib),
                        (layout.radar_calib(frame, scans=1), radar_calib)):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(format_calib(calib))
