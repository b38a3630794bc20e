"""The hand-built VoD-like sensor rig the test fixtures share (independent of lerojd.data.synth)."""

from __future__ import annotations

import numpy as np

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
