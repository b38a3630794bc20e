"""Shared fixtures: a VoD-like calibration built by hand (independent of the generator)."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd import torch_threads
from lerojd.data.calib import FrameCalib, SensorCalib
from tests.rig import P2, sensor_pose


@pytest.fixture
def frame_calib() -> FrameCalib:
    lidar = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([-0.3, 0.0, 0.3]), 0.0))
    radar = SensorCalib(P2=P2, R0=np.eye(3), Tr_velo_to_cam=sensor_pose(np.array([2.2, 0.05, -0.6]), 0.02))
    return FrameCalib(lidar=lidar, radar=radar)


@pytest.fixture
def one_torch_thread():
    """Run a test with one torch intra-op thread, restoring the previous count afterwards."""
    with torch_threads.one_torch_thread():
        yield
