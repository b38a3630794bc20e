"""Prediction writer: radar-frame detections -> camera-frame KITTI lines with alpha, 2D box and score."""

from __future__ import annotations

import numpy as np
import pytest

from lerojd.data.boxes import label_boxes_in_radar
from lerojd.data.calib import IMAGE_SIZE
from lerojd.data.predictions import (
    detections_to_labels,
    read_prediction_dir,
    read_prediction_file,
    write_prediction_file,
)
from lerojd.data.vod import _parse_labels_by_line, read_labels
from lerojd.errors import DataError


def radar_boxes(rng: np.random.Generator, k: int) -> np.ndarray:
    """Boxes in front of the radar (x forward 5..45 m, y left +-8 m), yaw in [-pi, pi)."""
    return np.column_stack([
        rng.uniform(5.0, 45.0, k), rng.uniform(-8.0, 8.0, k), rng.uniform(-1.5, 0.5, k),
        rng.uniform(0.5, 4.5, k), rng.uniform(0.5, 2.0, k), rng.uniform(1.0, 2.0, k), rng.uniform(-np.pi, np.pi, k),
    ])


def test_round_trip_back_to_the_radar_box(frame_calib):
    rng = np.random.default_rng(0)
    boxes = radar_boxes(rng, 50)
    lab = detections_to_labels(boxes, rng.random(50), rng.integers(0, 3, 50), frame_calib)
    back = label_boxes_in_radar(lab, frame_calib)
    np.testing.assert_allclose(back[:, :6], boxes[:, :6], atol=1e-4)
    yaw_err = np.angle(np.exp(1j * (back[:, 6] - boxes[:, 6])))
    np.testing.assert_allclose(yaw_err, 0.0, atol=1e-5)


def test_fields_alpha_2d_box_and_score(frame_calib):
    rng = np.random.default_rng(1)
    boxes = radar_boxes(rng, 40)
    scores, ids = rng.random(40), rng.integers(0, 3, 40)
    lab = detections_to_labels(boxes, scores, ids, frame_calib)
    assert list(lab.name[:3]) == [("Car", "Pedestrian", "Cyclist")[i] for i in ids[:3]]
    np.testing.assert_array_equal(lab.score, scores)
    assert (lab.truncated == 0).all() and (lab.occluded == 0).all()
    expected_alpha = np.angle(np.exp(1j * (lab.ry - np.arctan2(lab.loc[:, 0], lab.loc[:, 2]))))
    np.testing.assert_allclose(np.angle(np.exp(1j * (lab.alpha - expected_alpha))), 0.0, atol=1e-9)
    assert (lab.alpha >= -np.pi).all() and (lab.alpha < np.pi).all()
    width, height = IMAGE_SIZE
    left, top, right, bottom = lab.bbox.T
    assert (left >= 0).all() and (top >= 0).all() and (right <= width - 1).all() and (bottom <= height - 1).all()
    assert (right >= left).all() and (bottom > top).all()
    # a box 10 m straight ahead is about centred on the principal point and realistically high
    ahead = detections_to_labels(np.array([[10.0, 0.0, -0.5, 4.0, 1.8, 1.6, 0.0]]), [0.9], [0], frame_calib)
    (l, t, r, b), = ahead.bbox
    assert l < frame_calib.P2[0, 2] < r and b - t > 100


def test_boxes_leaving_the_image_are_clipped(frame_calib):
    near_side = np.array([[3.0, 4.0, -0.5, 4.0, 1.8, 1.6, 0.3]])  # mostly left of the image
    (l, t, r, b), = detections_to_labels(near_side, [0.5], [0], frame_calib).bbox
    assert l == 0.0 and 0 <= r <= IMAGE_SIZE[0] - 1 and 0 <= t < b <= IMAGE_SIZE[1] - 1


def test_bad_detections_are_rejected(frame_calib):
    with pytest.raises(ValueError, match="class ids"):
        detections_to_labels(np.zeros((1, 7)) + 1, [0.5], [3], frame_calib)
    with pytest.raises(ValueError, match="disagree"):
        detections_to_labels(np.ones((2, 7)), [0.5], [0, 1], frame_calib)


def test_write_and_read_prediction_files(frame_calib, tmp_path):
    rng = np.random.default_rng(2)
    lab = detections_to_labels(radar_boxes(rng, 7), rng.random(7), rng.integers(0, 3, 7), frame_calib)
    write_prediction_file(tmp_path / "00003.txt", lab)
    write_prediction_file(tmp_path / "00004.txt", detections_to_labels(np.zeros((0, 7)), [], [], frame_calib))
    (tmp_path / "notes.txt").write_text("not a frame\n")
    lines = (tmp_path / "00003.txt").read_text().splitlines()
    assert len(lines) == 7 and all(len(line.split()) == 16 for line in lines)
    back = read_prediction_dir(tmp_path)
    assert sorted(back) == ["00003", "00004"] and len(back["00004"]) == 0
    np.testing.assert_allclose(back["00003"].loc, lab.loc, atol=1e-4)
    np.testing.assert_allclose(back["00003"].score, lab.score, atol=1e-6)
    assert not list(tmp_path.glob(".*.tmp*"))  # atomic write left no temporary file


@pytest.mark.parametrize("line, message", [
    ("Car 0 0 0.1 10 20 30 80 1.5 1.6 4.0 1.0 1.5 10.0 0.2", r"00001\.txt:2: a prediction needs 16 fields"),
    ("Car 0 0 0.1 10 20 30 80 1.5 1.6 4.0 1.0 1.5 10.0", r"00001\.txt:2: expected 15 or 16 fields, got 14"),
    ("Car 0 0 0.1 10 20 30 80 1.5 1.6 4.0 1.0 1.5 ten 0.2 0.9", r"00001\.txt:2: non-numeric field"),
    ("Car 0 0 0.1 10 20 30 80 1.5 -1.6 4.0 1.0 1.5 10.0 0.2 0.9", r"00001\.txt:2: box size h w l must be positive"),
    ("Car 0 0 0.1 10 20 30 80 0 1.6 4.0 1.0 1.5 10.0 0.2 0.9", r"00001\.txt:2: box size h w l must be positive"),
])
def test_malformed_prediction_lines_name_file_and_line(tmp_path, line, message):
    good = "Car 0 0 0.1 10 20 30 80 1.5 1.6 4.0 1.0 1.5 10.0 0.2 0.9"
    (tmp_path / "00001.txt").write_text(f"{good}\n{line}\n")
    with pytest.raises(DataError, match=message):
        read_prediction_file(tmp_path / "00001.txt")


def test_vectorised_label_parsing_equals_the_line_by_line_reader(tmp_path):
    from tests.support.evaluation_scenes import write_scene

    gt_dir, dt_dir = write_scene(tmp_path, 0, 8)
    mixed = "Car 0 0 0 0 0 10 80 1 1 1 0 1 10 0\nPedestrian 0 1 0 0 0 10 80 1 1 1 0 1 10 0 0.5\n"
    (gt_dir / "00100.txt").write_text(mixed)  # 15 and 16 fields mixed: only the line-by-line path reads it
    for path in [*gt_dir.glob("*.txt"), *dt_dir.glob("*.txt")]:
        fast, ref = read_labels(path), _parse_labels_by_line(path.read_text(), str(path))
        for key, value in ref.__dict__.items():
            np.testing.assert_array_equal(getattr(fast, key), value, err_msg=f"{path.name} {key}")


def test_a_box_reaching_behind_the_camera_is_boxed_by_its_front_corners():
    from lerojd.data.predictions import project_boxes_2d
    from tests.support.rig import AXES, P2

    T = np.eye(4)
    T[:3, :3] = AXES  # sensor (x forward, y left, z up) = camera (z, -x, -y), both at the same origin
    box = np.array([[0.5, 0.0, 0.0, 4.0, 2.0, 1.5, 0.0]])  # spans x -1.5 .. 2.5 m: half of it behind
    fx, cx, cy = P2[0, 0], P2[0, 2], P2[1, 2]
    # the four corners at x = 2.5 m, y = +-1 m, z = +-0.75 m
    expected = [cx - fx * 1.0 / 2.5, cy - fx * 0.75 / 2.5, cx + fx * 1.0 / 2.5, cy + fx * 0.75 / 2.5]
    np.testing.assert_allclose(project_boxes_2d(box, T, P2)[0], expected, rtol=1e-9)
    behind = np.array([[-5.0, 0.0, 0.0, 4.0, 2.0, 1.5, 0.0]])
    np.testing.assert_array_equal(project_boxes_2d(behind, T, P2)[0], [0, 0, 0, 0])
