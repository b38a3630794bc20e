"""VoD layout I/O, calibration transforms, box frames and bad-input messages."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lerojd.data.boxes import camera_to_sensor, label_boxes_in_radar, points_in_boxes, sensor_to_camera
from lerojd.data.calib import format_calib, fov_mask, read_calib, transform_points
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import (
    Labels,
    camera_position,
    parse_labels,
    read_frame_ids,
    read_labels,
    read_lidar,
    read_pose,
    read_radar,
    write_labels,
    write_points,
    write_pose,
)
from lerojd.errors import DataError


def test_points_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    lidar, radar = rng.normal(size=(100, 4)).astype(np.float32), rng.normal(size=(30, 7)).astype(np.float32)
    write_points(tmp_path / "l.bin", lidar)
    write_points(tmp_path / "r.bin", radar)
    np.testing.assert_array_equal(read_lidar(tmp_path / "l.bin"), lidar)
    np.testing.assert_array_equal(read_radar(tmp_path / "r.bin"), radar)


def test_truncated_bin_names_file(tmp_path):
    path = tmp_path / "00001.bin"
    np.zeros(4 * 10 + 3, dtype=np.float32).tofile(path)
    with pytest.raises(DataError, match=r"00001\.bin.*not a whole number of 4-column"):
        read_lidar(path)


def test_nan_points_rejected(tmp_path):
    points = np.zeros((5, 7), dtype=np.float32)
    points[3, 1] = np.nan
    write_points(tmp_path / "r.bin", points)
    with pytest.raises(DataError, match=r"r\.bin: non-finite value .* point 3 of 5"):
        read_radar(tmp_path / "r.bin")


def test_missing_files_named(tmp_path):
    for reader in (read_lidar, read_labels, read_calib, read_pose, read_frame_ids):
        with pytest.raises(DataError, match="missing"):
            reader(tmp_path / "nothing")


def test_labels_round_trip(tmp_path):
    labels = Labels(
        name=np.array(["Car", "Pedestrian", "bicycle"], dtype=object), truncated=np.zeros(3),
        occluded=np.array([0, 1, 2]), alpha=np.array([0.1, -1.2, 3.0]),
        bbox=np.array([[10, 20, 100, 200], [0, 0, 50, 80], [5, 5, 6, 60]], dtype=float),
        dims_hwl=np.array([[1.5, 1.6, 3.9], [1.7, 0.6, 0.6], [1.1, 0.5, 1.7]]),
        loc=np.array([[1.0, 1.5, 10.0], [-3.0, 1.6, 20.5], [4.0, 1.4, 33.0]]), ry=np.array([0.3, -1.5, 2.9]),
        score=np.array([1.0, 0.75, 0.125]),
    )
    write_labels(tmp_path / "l.txt", labels)
    back = read_labels(tmp_path / "l.txt")
    assert list(back.name) == list(labels.name)
    for key in ("occluded", "bbox", "dims_hwl", "loc", "ry", "score", "alpha"):
        np.testing.assert_allclose(getattr(back, key), getattr(labels, key), atol=1e-4)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("Car 0 0 0.1 1 2 3 4 1.5 1.6", "expected 15 or 16 fields, got 10"),
        ("Car 0 0 0.1 1 2 3 4 1.5 1.6 3.9 1 1 x 0.2", "non-numeric field"),
        ("Car 0 0 0.1 1 2 3 4 1.5 0 3.9 1 1 10 0.2", "box size h w l must be positive"),
    ],
)
def test_malformed_label_line_named(line, message):
    with pytest.raises(DataError, match=rf"frame\.txt:2: {message}"):
        parse_labels("Car 0 0 0 1 2 3 4 1.5 1.6 3.9 1 1 10 0.2\n" + line + "\n", source="frame.txt")


def test_bad_calib_named(tmp_path, frame_calib):
    text = format_calib(frame_calib.radar).replace("R0_rect: ", "R0_rect: 1 2 ")
    (tmp_path / "c.txt").write_text(text)
    with pytest.raises(DataError, match=r"c\.txt:5: R0_rect has 11 values, expected 9"):
        read_calib(tmp_path / "c.txt")


def test_calib_round_trip_and_transforms(tmp_path, frame_calib):
    (tmp_path / "c.txt").write_text(format_calib(frame_calib.lidar))
    np.testing.assert_allclose(read_calib(tmp_path / "c.txt").T_cam_sensor, frame_calib.T_cam_lidar, atol=1e-10)
    xyz = np.random.default_rng(1).uniform(-30, 30, size=(200, 3))
    there = transform_points(frame_calib.T_radar_lidar, xyz)
    np.testing.assert_allclose(transform_points(frame_calib.T_lidar_radar, there), xyz, atol=1e-9)
    # the radar sits 2.5 m ahead of and 0.9 m below the lidar in this calibration
    origin_lidar = transform_points(frame_calib.T_lidar_radar, np.zeros((1, 3)))[0]
    np.testing.assert_allclose(origin_lidar[[0, 2]], [2.5, -0.9], atol=1e-9)


def test_fov_mask(frame_calib):
    xyz = np.array([[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0], [10.0, 30.0, 0.0]])  # ahead, behind, far left
    np.testing.assert_array_equal(fov_mask(xyz, frame_calib.T_cam_radar, frame_calib.P2), [True, False, False])


def tilted_frames(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """T_cam_lidar of a camera pitched 7 deg (as VoD's is), and a radar tilted a few degrees against the lidar."""
    def rot(axis, angle):
        c, s = np.cos(angle), np.sin(angle)
        i, j = [k for k in range(3) if k != axis]
        R = np.eye(3)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R
    T_cam_lidar, T_radar_lidar = np.eye(4), np.eye(4)
    T_cam_lidar[:3, :3] = rot(0, np.deg2rad(7.0)) @ np.array([[0.0, -1, 0], [0, 0, -1], [1, 0, 0]])
    T_cam_lidar[:3, 3] = [0.15, -0.46, -0.9]
    T_radar_lidar[:3, :3] = rot(2, rng.uniform(-0.1, 0.1)) @ rot(1, rng.uniform(-0.05, 0.05)) @ rot(0, 0.03)
    T_radar_lidar[:3, 3] = [-2.5, -0.2, 0.9]
    return T_cam_lidar, T_radar_lidar


def test_box_frames_round_trip():
    rng = np.random.default_rng(2)
    T_cam_lidar, T_radar_lidar = tilted_frames(rng)
    loc = np.column_stack([rng.uniform(-10, 10, 50), rng.uniform(1, 2, 50), rng.uniform(2, 50, 50)])
    dims = rng.uniform(0.5, 4, size=(50, 3))
    ry = rng.uniform(-np.pi, np.pi, 50)
    boxes = camera_to_sensor(loc, dims, ry, T_cam_lidar, T_radar_lidar)
    loc2, dims2, ry2 = sensor_to_camera(boxes, T_cam_lidar, T_radar_lidar)
    np.testing.assert_allclose(loc2, loc, atol=1e-5)  # the boxes are float32
    np.testing.assert_allclose(dims2, dims, atol=1e-6)
    np.testing.assert_allclose(np.angle(np.exp(1j * (ry2 - ry))), 0, atol=1e-6)
    # and from the sensor side: a float32 box survives camera and back to float32 rounding
    again = camera_to_sensor(loc2, dims2, ry2, T_cam_lidar, T_radar_lidar)
    np.testing.assert_allclose(again[:, :6], boxes[:, :6], atol=1e-5)
    np.testing.assert_allclose(np.angle(np.exp(1j * (again[:, 6] - boxes[:, 6]))), 0, atol=1e-6)


def test_boxes_are_upright_in_the_lidar_frame():
    """VoD's definition: the box stands on `loc` along the lidar's z axis, heading -(ry + pi/2) about lidar z."""
    T_cam_lidar, _ = tilted_frames(np.random.default_rng(3))
    loc, dims, ry = np.array([[1.0, 1.2, 15.0]]), np.array([[1.6, 1.8, 4.2]]), np.array([0.3])
    box = camera_to_sensor(loc, dims, ry, T_cam_lidar)[0]
    bottom = transform_points(np.linalg.inv(T_cam_lidar), loc)[0]
    np.testing.assert_allclose(box[:3], bottom + [0, 0, 0.8], atol=1e-5)
    assert box[6] == pytest.approx(-(0.3 + np.pi / 2), abs=1e-6)
    # a camera-upright reading (centre h/2 above loc along camera -y) would be 7 deg off vertical: 0.1 m here
    camera_upright = transform_points(np.linalg.inv(T_cam_lidar), loc - [[0, 0.8, 0]])[0]
    assert np.linalg.norm(camera_upright - box[:3]) > 0.09


def test_box_yaw_follows_kitti_convention(frame_calib):
    # a car facing camera +x (ry = 0) heads to the sensor's right: yaw ~ -pi/2 (+ the radar's 0.02 yaw)
    labels = Labels(name=np.array(["Car"], dtype=object), truncated=np.zeros(1), occluded=np.zeros(1, dtype=np.int64),
                    alpha=np.zeros(1), bbox=np.zeros((1, 4)), dims_hwl=np.array([[1.5, 1.6, 3.9]]),
                    loc=np.array([[0.0, 1.0, 10.0]]), ry=np.array([0.0]), score=np.ones(1))
    boxes = label_boxes_in_radar(labels, frame_calib)
    assert boxes[0, 6] == pytest.approx(-np.pi / 2 - 0.02, abs=1e-5)
    inside = points_in_boxes(boxes[:, :3], boxes)
    assert inside[0, 0]


def test_pose_round_trip(tmp_path):
    rng = np.random.default_rng(4)
    transforms = {key: rng.normal(size=(4, 4)) for key in ("UTMToCamera", "odomToCamera", "mapToCamera")}
    write_pose(tmp_path / "p.json", transforms)
    lines = (tmp_path / "p.json").read_text().splitlines()
    assert [next(iter(json.loads(line))) for line in lines] == ["odomToCamera", "mapToCamera", "UTMToCamera"]
    back = read_pose(tmp_path / "p.json")
    for key, T in transforms.items():
        np.testing.assert_array_equal(back[key], T)


def test_camera_position_is_the_translation_of_odom_to_camera(tmp_path):
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [0, 0, -1], [1, 0, 0]]
    T[:3, 3] = [5.0, -2.0, 1.3]
    write_pose(tmp_path / "p.json", {"odomToCamera": T})
    np.testing.assert_array_equal(camera_position(read_pose(tmp_path / "p.json"), tmp_path / "p.json"), [5, -2, 1.3])


ZERO_POSE = json.dumps({"odomToCamera": [0] * 16})


@pytest.mark.parametrize("text, message", [
    ('{"odomToCamera": [1, 2, 3]}\n', r"p.json:1: not a JSON object of 4x4 transforms"),
    (f"{ZERO_POSE}\n{ZERO_POSE}\n", r"p.json:2: transform 'odomToCamera' is given twice"),
    (f"{ZERO_POSE}\nnot json\n", r"p.json:2: not a JSON object"),
])
def test_bad_pose_files_name_the_line(tmp_path, text, message):
    (tmp_path / "p.json").write_text(text)
    with pytest.raises(DataError, match=message):
        read_pose(tmp_path / "p.json")


def test_index_set_round_trip(tmp_path):
    sets = IndexSet(["00001", "00002", "00007"], [np.array([0, 5, 9]), np.array([], dtype=int), np.arange(4)])
    digest = sets.save(tmp_path / "i.npz")
    assert len(digest) == 64
    back = IndexSet.load(tmp_path / "i.npz")
    assert back.frames == sets.frames
    np.testing.assert_array_equal(back["00001"], [0, 5, 9])
    assert len(back["00002"]) == 0
    with pytest.raises(DataError, match="frame 00003 is not in this index set"):
        back["00003"]
