"""The common point layout (docs/conventions.md, section 2): columns by name, per sensor."""

from __future__ import annotations

import numpy as np

from lerojd.data.features import COLUMN, FEATURES, lidar_features, radar_features
from lerojd.data.vod import RADAR_COLUMNS


def test_radar_file_columns_land_in_the_columns_of_their_name():
    rows = np.arange(1, 15, dtype=np.float32).reshape(2, 7)  # x y z rcs v_r v_r_compensated time
    out = radar_features(rows)
    names = {"v_r_compensated": "v_r_comp"}
    for i, name in enumerate(RADAR_COLUMNS):
        np.testing.assert_array_equal(out[:, COLUMN[names.get(name, name)]], rows[:, i])
    np.testing.assert_array_equal(out[:, COLUMN["is_radar"]], [1, 1])
    np.testing.assert_array_equal(out[:, COLUMN["intensity"]], [0, 0])


def test_lidar_points_carry_reflectance_in_intensity_and_zero_radar_columns():
    xyz = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    out = lidar_features(xyz, np.array([0.25, 0.75]))
    assert out.shape == (2, len(FEATURES)) and out.dtype == np.float32
    np.testing.assert_array_equal(out[:, :3], xyz)
    np.testing.assert_array_equal(out[:, COLUMN["intensity"]], [0.25, 0.75])
    for name in ("rcs", "v_r", "v_r_comp", "time", "is_radar"):
        np.testing.assert_array_equal(out[:, COLUMN[name]], [0, 0])
