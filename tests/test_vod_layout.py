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
