"""Calibration transforms by hand: KITTI's rectification order, the image bounds, P2's fourth column."""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import IMAGE_SIZE, SensorCalib, format_calib, fov_mask, project_to_image, read_calib
from tests.support.rig import P2, rot_z, sensor_pose


def test_rectification_is_applied_after_the_sensor_transform(tmp_path):
    # KITTI: x_rect = R0_rect @ (Tr_velo_to_cam @ x); with a non-identity R0 the order matters
    R0 = rot_z(0.1) @ np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.05), -np.sin(0.05)], [0.0, np.sin(0.05), np.cos(0.05)]])
    Tr = sensor_pose(np.array([2.2, 0.05, -0.6]), 0.02)
    (tmp_path / "c.txt").write_text(format_calib(SensorCalib(P2=P2, R0=R0, Tr_velo_to_cam=Tr)))
    T = read_calib(tmp_path / "c.txt").T_cam_sensor
    p = np.array([12.0, -3.0, 0.5])
    np.testing.assert_allclose(T[:3, :3] @ p + T[:3, 3], R0 @ (Tr[:3, :3] @ p + Tr[:3, 3]), atol=1e-9)


def test_the_field_of_view_is_the_whole_image_width():
    # camera frame = sensor frame here (x right, y down, z forward): a point at depth 10 m projects to
    # u = cx + fx x / 10; the image is 1936 px wide and 1216 px high
    T = np.eye(4)
    fx, cx = P2[0, 0], P2[0, 2]
    width, height = IMAGE_SIZE

    def x_at(u: float) -> float:  # the x that projects to column u at 10 m
        return (u - cx) * 10.0 / fx

    xyz = np.array([[x_at(1500.0), 0.0, 10.0], [x_at(width - 0.5), 0.0, 10.0], [x_at(width + 0.5), 0.0, 10.0],
                    [x_at(-0.5), 0.0, 10.0], [0.0, 0.0, -10.0]])
    np.testing.assert_array_equal(fov_mask(xyz, T, P2), [True, True, False, False, False])
    assert height < 1500.0 < width


def test_projection_uses_p2s_fourth_column():
    # KITTI's P2 carries the camera's baseline as -fx * b in its fourth column
    P = P2.copy()
    P[0, 3] = -P2[0, 0] * 0.06
    uv, depth = project_to_image(np.array([[1.0, 0.5, 10.0]]), P)
    np.testing.assert_allclose(depth, [10.0])
    np.testing.assert_allclose(uv[0], [P2[0, 2] + P2[0, 0] * (1.0 - 0.06) / 10.0, P2[1, 2] + P2[1, 1] * 0.05])
