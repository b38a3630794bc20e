"""Shared fixtures: a VoD-like calibration built by hand (independent of the generator)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lerojd.data.calib import FrameCalib, SensorCalib

# sensor (x forward, y left, z up) -> camera (x right, y down, z forward)
AXES = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def sensor_to_camera(position_in_cam_axes: np.ndarray, yaw: float) -> np.ndarray:
    """4x4 sensor -> camera; the sensor sits at `position` (sensor axes, metres from the camera), yawed by `yaw`."""
    T = np.eye(4)
    T[:3, :3] = AXES @ rot_z(yaw)
    T[:3, 3] = AXES @ position_in_cam_axes
    return T


P2 = np.array([[1495.47, 0.0, 961.27, 0.0], [0.0, 1495.47, 624.90, 0.0], [0.0, 0.0, 1.0, 0.0]])


@pytest.fixture
def frame_calib() -> FrameCalib:
    lidar = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_to_camera(np.array([-0.3, 0.0, 0.3]), 0.0))
    radar = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_to_camera(np.array([2.2, 0.05, -0.6]), 0.02))
    return FrameCalib(lidar=lidar, radar=radar)


@pytest.fixture
def one_torch_thread():
    """Run a test with one torch intra-op thread, restoring the previous count afterwards."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
