"""Fidelity on real VoD files: three of the devkit's example frames (tests/support/data/vod_example), read by lerojd and
by the devkit's own functions (`vod-tudelft`), must agree on clouds, calibration, radar-frame boxes, poses and
ego positions; `lerojd split` by sequences runs on them. The mini-VoD's pose files are read by the devkit too,
and its labels describe, by the devkit's own box construction, the boxes it simulated.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from lerojd.data.boxes import label_boxes_in_radar, radar_boxes_to_camera
from lerojd.data.calib import transform_points
from lerojd.data.dataset import FrameAssembler
from lerojd.data.indexsets import IndexSet
from lerojd.data.synth.frame import simulate_frame, write_frame
from lerojd.data.synth.labels import frame_labels
from lerojd.data.synth.scene import build_scene
from lerojd.data.synth.sensors import LidarSpec, RadarSpec, Rig, camera_matrix
from lerojd.data.vod import VodLayout, camera_position, format_labels, read_labels, read_lidar, read_pose, read_radar
from tests.support.vod_example import FRAMES, write_vod_example

DEVKIT_MISSING = "the VoD devkit (vod-tudelft, in the test extra) is not installed"
vod_config = pytest.importorskip("vod.configuration", reason=DEVKIT_MISSING)
vod_frame = pytest.importorskip("vod.frame", reason=DEVKIT_MISSING)
vod_helpers = pytest.importorskip("vod.visualization.helpers", reason=DEVKIT_MISSING)

CENTRE_TOLERANCE = 1e-5  # m: the target for radar-frame box centres against the devkit
HEADING_TOLERANCE = 1e-6  # rad


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return write_vod_example(tmp_path_factory.mktemp("vod"))


def devkit(root, frame):
    """The devkit's loader and transforms of one frame."""
    loader = vod_frame.FrameDataLoader(kitti_locations=vod_config.KittiLocations(root_dir=str(root)),
                                       frame_number=frame)
    return loader, vod_frame.FrameTransformMatrix(loader)


def devkit_radar_boxes(loader, transforms, label_lines=None):
    """Centres (N, 3), yaws (N,) and (l, w, h) (N, 3) of the devkit's label boxes moved into the radar frame.

    The devkit builds each box upright in the lidar frame and moves its 8 corners; the centre is their mean,
    the heading the direction from the back face's centre to the front face's, projected on the radar's xy.
    """
    labels = vod_frame.FrameLabels(label_lines if label_lines is not None else loader.get_labels())
    boxes = vod_helpers.get_transformed_3d_label_corners(labels, transforms.t_radar_lidar, transforms.t_camera_lidar)
    corners = np.array([b["corners_3d_transformed"][:, :3] for b in boxes], dtype=np.float64)
    forward = corners[:, [0, 1, 4, 5]].mean(axis=1) - corners[:, [2, 3, 6, 7]].mean(axis=1)
    lwh = np.array([[d["l"], d["w"], d["h"]] for d in labels.labels_dict])
    return corners.mean(axis=1), np.arctan2(forward[:, 1], forward[:, 0]), lwh


def angle_error(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a, dtype=np.float64) - b))))


@pytest.mark.parametrize("frame", FRAMES)
def test_clouds_and_calibration_equal_the_devkit(root, frame):
    loader, transforms = devkit(root, frame)
    layout = VodLayout(root, radar_scans=1)
    np.testing.assert_array_equal(read_lidar(layout.lidar_bin(frame)), loader.get_lidar_scan())
    np.testing.assert_array_equal(read_radar(layout.radar_bin(frame)), loader.get_radar_scan())
    calib = layout.calib(frame)
    np.testing.assert_allclose(calib.T_cam_lidar, transforms.t_camera_lidar, atol=1e-6)
    np.testing.assert_allclose(calib.T_cam_radar, transforms.t_camera_radar, atol=1e-6)
    np.testing.assert_allclose(calib.T_radar_lidar, transforms.t_radar_lidar, atol=1e-6)
    np.testing.assert_allclose(calib.P2, transforms.camera_projection_matrix, atol=1e-6)


@pytest.mark.parametrize("frame", FRAMES)
def test_lidar_in_the_radar_frame_equals_the_devkit(root, frame):
    loader, transforms = devkit(root, frame)
    lidar = loader.get_lidar_scan()
    theirs = vod_frame.homogeneous_transformation(np.column_stack([lidar[:, :3], np.ones(len(lidar))]),
                                                  transforms.t_radar_lidar)[:, :3]
    assembler = FrameAssembler(VodLayout(root), "L")
    ours = transform_points(assembler.layout.calib(frame).T_radar_lidar, assembler.lidar_rows(frame)[:, :3])
    np.testing.assert_allclose(ours, theirs, atol=2e-5)


@pytest.mark.parametrize("frame", FRAMES)
def test_radar_frame_boxes_equal_the_devkits(root, frame):
    loader, transforms = devkit(root, frame)
    centre, yaw, lwh = devkit_radar_boxes(loader, transforms)
    layout = VodLayout(root)
    boxes = label_boxes_in_radar(read_labels(layout.label(frame)), layout.calib(frame)).astype(np.float64)
    assert len(boxes) == len(centre) > 10
    assert np.abs(boxes[:, :3] - centre).max() < CENTRE_TOLERANCE
    assert angle_error(boxes[:, 6], yaw).max() < HEADING_TOLERANCE
    np.testing.assert_allclose(boxes[:, 3:6], lwh, rtol=1e-6)


@pytest.mark.parametrize("frame", FRAMES)
def test_radar_boxes_go_back_to_the_label_fields(root, frame):
    """The inverse conversion (prediction files) gives back the label's fields to float32 precision."""
    layout = VodLayout(root)
    labels, calib = read_labels(layout.label(frame)), layout.calib(frame)
    loc, dims, ry = radar_boxes_to_camera(label_boxes_in_radar(labels, calib), calib)
    np.testing.assert_allclose(loc, labels.loc, atol=5e-6)
    np.testing.assert_allclose(dims, labels.dims_hwl, rtol=1e-6)
    assert angle_error(ry, labels.ry).max() < 1e-6


@pytest.mark.parametrize("frame", FRAMES)
def test_poses_and_camera_positions_equal_the_devkits(root, frame):
    loader, transforms = devkit(root, frame)
    path = VodLayout(root).pose(frame)
    pose = read_pose(path)
    assert list(pose) == ["odomToCamera", "mapToCamera", "UTMToCamera"]
    odom, mapped, utm = transforms.get_world_transform()
    for ours, theirs in zip(pose.values(), (odom, mapped, utm), strict=True):
        np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-4)  # the devkit reads float32
    position = camera_position(pose, path)
    np.testing.assert_allclose(position, transforms.t_odom_camera[:3, 3], atol=1e-5)
    assert position[2] == pytest.approx(1.30, abs=0.01)  # the camera's height, the same in every frame


def test_split_by_sequences_runs_on_the_real_files(tmp_path):
    """Frames renamed to consecutive ids: the sequence cut follows the ego's real movement between them."""
    rename = {"00549": "00001", "01047": "00002", "01201": "00003"}
    root = write_vod_example(tmp_path / "vod", train=FRAMES, val=FRAMES[2:], rename=rename)
    steps = np.linalg.norm(np.diff([read_pose(VodLayout(root).pose(f))["odomToCamera"][:3, 3]
                                    for f in ("00001", "00002", "00003")], axis=0), axis=1)
    assert 30 < steps.min() and steps.max() < 60  # 34.6 m and 53.1 m: the frames are 500 and 150 ids apart
    records = {}
    for max_step in (25.0, 40.0):
        out = tmp_path / f"split{max_step:.0f}"
        subprocess.run([sys.executable, "-m", "lerojd.cli", "split", "--data-root", str(root), "--method",
                        "sequences", "--max-step", str(max_step), "--out-dir", str(out)], check=True,
                       capture_output=True, text=True)
        records[max_step] = json.loads((out / "split.json").read_text())
    assert [s["frames"] for s in records[25.0]["sequences"]] == [1, 1, 1]
    assert [s["frames"] for s in records[40.0]["sequences"]] == [2, 1]


def test_mini_vod_pose_files_are_read_by_the_devkit(tmp_path):
    """The generator writes VoD's format (three JSON lines) and meaning (camera -> odometry)."""
    spec_lidar, spec_radar, rig = LidarSpec(), RadarSpec(), Rig()
    scene = build_scene(np.random.default_rng(0), 5)
    frame = simulate_frame(scene, 2, np.random.default_rng(1), rig, spec_lidar, spec_radar)
    layout = VodLayout(tmp_path)
    write_frame(layout, "00002", frame, {"lidar": "", "radar": ""})
    loader = vod_frame.FrameDataLoader(kitti_locations=vod_config.KittiLocations(root_dir=str(tmp_path)),
                                       frame_number="00002")
    odom, _, _ = vod_frame.FrameTransformMatrix(loader).get_world_transform()
    T_world_ego = scene.ego.pose(scene.frame_time(2))
    camera_world = transform_points(T_world_ego @ rig.T_ego_cam, np.zeros((1, 3)))[0]
    np.testing.assert_allclose(odom[:3, 3], camera_world, atol=1e-3)
    assert odom[2, 3] == pytest.approx(1.30, abs=1e-6)


def test_mini_vod_labels_are_vods_boxes():
    """The devkit's box construction on generated label lines gives back the simulated boxes (radar frame)."""
    rig = Rig()
    boxes = np.array([[12.0, 2.0, 0.8, 4.2, 1.8, 1.6, 0.4], [25.0, -4.0, 0.9, 0.6, 0.5, 1.75, -2.5],
                      [38.0, 6.0, 0.9, 1.9, 0.7, 1.7, 3.0]])  # ego frame, as the generator's actors
    labels, keep = frame_labels(boxes, np.array(["Car", "Pedestrian", "Cyclist"]), np.ones(3), np.ones(3),
                                np.eye(4), rig.T_cam_ego, rig.T_ego_lidar, camera_matrix())
    assert list(keep) == [0, 1, 2]
    cal = {"lidar": rig.calib("lidar"), "radar": rig.calib("radar")}

    class Transforms:  # the two matrices the devkit's corner function takes
        t_camera_lidar = cal["lidar"].T_cam_sensor
        t_radar_lidar = np.linalg.inv(cal["radar"].T_cam_sensor) @ cal["lidar"].T_cam_sensor

    centre, yaw, _ = devkit_radar_boxes(None, Transforms, format_labels(labels).splitlines())
    T_radar_ego = np.linalg.inv(rig.T_ego_radar)
    truth = transform_points(T_radar_ego, boxes[:, :3])
    heading = np.column_stack([np.cos(boxes[:, 6]), np.sin(boxes[:, 6]), np.zeros(3)]) @ T_radar_ego[:3, :3].T
    # label files hold 4 decimals; the lidar's 0.15 deg mounting tilt against the ego bends the heading slightly
    assert np.abs(centre - truth).max() < 2e-4
    assert angle_error(yaw, np.arctan2(heading[:, 1], heading[:, 0])).max() < 5e-4


def test_dedup_on_the_real_files_keeps_each_distinct_point_once(tmp_path):
    """`lerojd dedup` on VoD's own clouds (every point stored twice, VoD issue #72), crop off: one of each."""
    root = write_vod_example(tmp_path / "vod", train=FRAMES, val=FRAMES[2:])
    split = tmp_path / "split"
    split.mkdir()
    for name, ids in (("train", FRAMES[:2]), ("val", FRAMES[2:]), ("test", FRAMES[2:])):
        (split / f"{name}.txt").write_text("".join(f"{i}\n" for i in ids))
    subprocess.run([sys.executable, "-m", "lerojd.cli", "dedup", "--data-root", str(root), "--split-dir", str(split),
                    "--no-crop", "--out", str(tmp_path / "base.npz"), "--manifest", str(tmp_path / "base.json")],
                   check=True, capture_output=True, text=True)
    base = IndexSet.load(tmp_path / "base.npz")
    for frame in FRAMES:
        cloud = devkit(root, frame)[0].get_lidar_scan()
        distinct = np.unique(cloud, axis=0)
        assert len(distinct) * 2 == len(cloud)  # the duplication the paper removes
        kept = cloud[base[frame]]
        assert len(kept) == len(distinct)
        np.testing.assert_array_equal(np.unique(kept, axis=0), distinct)
