"""Pieces of the mini-VoD generator by hand (lerojd/data/synth): the plan's two training sequences at any val
share, the labels' 50 m range, the pose files' world -> camera transform, and rays that never hit behind the
lidar."""

from __future__ import annotations

import numpy as np

from lerojd.data.synth import SynthSpec, plan_sequences
from lerojd.data.synth.frame import simulate_frame
from lerojd.data.synth.labels import frame_labels
from lerojd.data.synth.lidar import scan
from lerojd.data.synth.scene import BUILDING, Actors, BoxSet, EgoTrack, Scene
from lerojd.data.synth.sensors import LidarSpec, RadarSpec, Rig, camera_matrix, pose


def empty_boxes() -> BoxSet:
    return BoxSet(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64))


def no_actors() -> Actors:
    z3 = np.zeros((0, 3))
    return Actors(np.zeros(0, dtype=object), z3, z3, z3, np.zeros(0), np.zeros(0, dtype=np.int64), z3, z3, np.zeros(0))


def test_two_training_sequences_stay_whatever_the_val_share():
    for n in (30, 100, 320):
        plan = plan_sequences(n, np.random.default_rng([1, 0]), SynthSpec(val_share=0.95))
        assert sum(p.split == "train" for p in plan) == 2 and any(p.split == "val" for p in plan)


def test_labels_reach_50_m_from_the_lidar_in_the_plane():
    rig = Rig()
    # two pedestrians ahead and to the left, 49.2 m and 51.5 m from the lidar (planar), inside the camera's view
    boxes = np.array([[45.0, 20.0, 0.85, 0.6, 0.6, 1.7, 0.0], [45.0, 25.0, 0.85, 0.6, 0.6, 1.7, 0.0]])
    labels, keep = frame_labels(boxes, np.array(["Pedestrian"] * 2, dtype=object), np.array([5, 5]),
                                np.array([5, 5]), np.eye(4), rig.T_cam_ego, rig.T_ego_lidar, camera_matrix())
    assert keep.tolist() == [0] and len(labels) == 1


def test_the_pose_file_maps_the_camera_frame_into_the_world():
    t = np.arange(0.0, 2.0, 0.01)
    ego = EgoTrack(t, np.column_stack([100.0 + 5.0 * t, 50.0 + 2.0 * t]), 0.4 + 0.3 * t)  # driving and turning
    building = BoxSet(np.array([[130.0, 80.0, 5.0]]), np.array([[5.0, 5.0, 5.0]]), np.zeros(1), np.full(1, 0.3),
                      np.full(1, BUILDING))
    scene = Scene(building, no_actors(), ego, "drive", 10)
    rig = Rig()
    frame = simulate_frame(scene, 5, np.random.default_rng(0), rig, LidarSpec(azimuth_step_deg=3.0), RadarSpec())
    # VoD's odomToCamera (docs/vod.md, section 5): camera -> odometry, its translation the camera's position
    camera_in_world = (ego.pose(scene.frame_time(5)) @ rig.T_ego_cam)[:, 3]
    np.testing.assert_allclose(frame.T_odom_cam @ [0, 0, 0, 1], camera_in_world, atol=1e-9)
    ahead = ego.pose(scene.frame_time(5)) @ rig.T_ego_cam @ np.array([0.0, 0.0, 10.0, 1.0])  # camera z: forward
    np.testing.assert_allclose(frame.T_odom_cam @ [0, 0, 10, 1], ahead, atol=1e-9)


def test_no_ray_hits_behind_the_lidar():
    # slab entries at t <= 0 are no hits: a wall behind the lidar, and a box the lidar stands inside (its
    # housing), take no ray from the scene in front
    def box(x, z, size):
        return [x, 0.0, z, *size]

    def sweep(rows):
        rows = np.asarray(rows, dtype=np.float64)
        n = len(rows)
        world = BoxSet(rows[:, :3], rows[:, 3:6] / 2, np.zeros(n), np.full(n, 0.3), np.full(n, BUILDING))
        return scan(pose([0.0, 0.0, 1.8]), world, empty_boxes(), np.zeros(0, dtype=np.int64), np.zeros((0, 7)),
                    np.random.default_rng(0), LidarSpec())

    wall = box(30.0, 5.0, (1.0, 40.0, 10.0))
    front = sweep([wall])
    assert (front.world[:, 0] > 29.0).sum() > 500
    for extra in (box(-10.0, 5.0, (1.0, 40.0, 10.0)), box(0.0, 1.8, (0.4, 0.4, 0.4))):
        np.testing.assert_array_equal(sweep([wall, extra]).world, front.world)
