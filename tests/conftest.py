"""Shared fixtures: a VoD-like calibration built by hand (independent of the generator); the quick study, as
`make quick` runs it in a fresh checkout (tests/workflow/test_run.py, and the local run SLURM's is held
against)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from lerojd.data.calib import FrameCalib, SensorCalib
from lerojd.runtime import threads as torch_threads
from tests.support.rig import P2, sensor_pose
from tests.support.workflow_helpers import clean_env, make_checkout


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


@pytest.fixture(scope="session")
def quick_study(tmp_path_factory):
    """quick/ of a fresh checkout after `make quick`, as typed (config/quick.yaml); its checkout is the parent."""
    checkout = make_checkout(tmp_path_factory.mktemp("quick_checkout"))
    made = subprocess.run(["make", "quick"], cwd=checkout, capture_output=True, text=True, env=clean_env())
    assert made.returncode == 0, made.stdout[-3000:] + made.stderr[-3000:]
    return checkout / "quick"
