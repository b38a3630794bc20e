"""VoD files the readers must refuse (docs/conventions.md, section 8): frame ids that are not 5 digits,
point clouds with infinite values."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.data.vod import read_frame_ids, read_lidar, write_points
from lerojd.errors import DataError


@pytest.mark.parametrize("token", ["0042", "000042", "00a42"])
def test_frame_ids_are_five_digits(tmp_path, token):
    path = tmp_path / "train.txt"
    path.write_text(f"00001\n{token}\n")
    with pytest.raises(DataError, match=rf"train\.txt:2: expected a 5-digit frame id, got '{token}'"):
        read_frame_ids(path)
    path.write_text("00001\n\n00007\n")
    assert read_frame_ids(path) == ["00001", "00007"]


@pytest.mark.parametrize("value", [np.inf, -np.inf])
def test_infinite_points_are_refused(tmp_path, value):
    points = np.zeros((4, 4), dtype=np.float32)
    points[2, 0] = value
    write_points(tmp_path / "l.bin", points)
    with pytest.raises(DataError, match=r"l\.bin: non-finite value .* point 2 of 4"):
        read_lidar(tmp_path / "l.bin")


def test_paths_are_the_vod_layout(tmp_path):
    # docs/vod.md, section 1: one lidar folder, the single radar scan in radar/, five scans in radar_5frames/
    from lerojd.data.vod import VodLayout

    layout = VodLayout(tmp_path)
    rel = {name: str(path.relative_to(tmp_path)) for name, path in {
        "lidar": layout.lidar_bin("00042"), "radar1": layout.radar_bin("00042", 1),
        "radar5": layout.radar_bin("00042", 5), "radar_default": layout.radar_bin("00042"),
        "lidar_calib": layout.lidar_calib("00042"), "radar_calib": layout.radar_calib("00042", 1),
        "label": layout.label("00042"), "pose": layout.pose("00042"), "train": layout.image_set("train")}.items()}
    assert rel == {"lidar": "lidar/training/velodyne/00042.bin", "radar1": "radar/training/velodyne/00042.bin",
                   "radar5": "radar_5frames/training/velodyne/00042.bin",
                   "radar_default": "radar_5frames/training/velodyne/00042.bin",
                   "lidar_calib": "lidar/training/calib/00042.txt", "radar_calib": "radar/training/calib/00042.txt",
                   "label": "lidar/training/label_2/00042.txt", "pose": "lidar/training/pose/00042.json",
                   "train": "lidar/ImageSets/train.txt"}
