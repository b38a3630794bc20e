"""One mini-VoD frame: lidar sweep, 5-scan radar, labels and pose, and writing it in the VoD layout.

A frame is a pure function of its sequence's scene, its index in the sequence and its own generator,
so frames (or sequences) can be simulated in any order or in parallel and still give the same files.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerojd.data.synth.labels import frame_labels
from lerojd.data.synth.lidar import scan
from lerojd.data.synth.radar import simulate
from lerojd.data.synth.scene import Scene
from lerojd.data.synth.sensors import LidarSpec, RadarSpec, Rig, camera_matrix, pose
from lerojd.data.vod import Labels, VodLayout, write_labels, write_points, write_pose


@dataclass(frozen=True)
class Frame:
    """lidar (N, 4) float32 lidar frame, each return once; radar (M, 7) float32 radar frame, 5 scans;
    labels in the camera frame; T_odom_cam (4, 4) camera -> world (odometry): the camera's pose, which VoD's
    pose files call `odomToCamera`."""

    lidar: np.ndarray
    radar: np.ndarray
    labels: Labels
    T_odom_cam: np.ndarray


# The map and UTM frames of the pose files: fixed offsets from the odometry frame (a Delft-like UTM 31N
# position and grid convergence), so that the files carry all three of VoD's transforms.
T_MAP_ODOM = pose([-747.8, 1021.6, 0.0])
T_UTM_MAP = pose([594620.0, 5761497.0, 0.0], yaw=np.deg2rad(1.07))


def simulate_frame(scene: Scene, index: int, rng: np.random.Generator, rig: Rig,
                   lidar_spec: LidarSpec, radar_spec: RadarSpec) -> Frame:
    """Simulate frame `index` of `scene` (time index * FRAME_DT)."""
    t = scene.frame_time(index)
    T_world_ego = scene.ego.pose(t)
    boxes = scene.actors.boxes_at(t)
    sweep = scan(T_world_ego @ rig.T_ego_lidar, scene.static, scene.actors.parts_at(t), scene.actors.part_owner,
                 boxes, rng, lidar_spec)
    radar = simulate(scene, t, rig.T_ego_radar, sweep, rng, radar_spec)
    labels, _ = frame_labels(boxes, scene.actors.name, sweep.visible, sweep.footprint, np.linalg.inv(T_world_ego),
                             rig.T_cam_ego, rig.T_ego_lidar, camera_matrix())
    return Frame(sweep.points, radar, labels, T_world_ego @ rig.T_ego_cam)


def write_frame(layout: VodLayout, frame: str, data: Frame, calib_text: dict[str, str]) -> None:
    """Write one frame's files under layout.root. calib_text: {"lidar": ..., "radar": ...} file contents.

    Lidar rows are written twice, each return followed by its copy, as VoD's files hold every point twice
    (VoD issue #72; dual-return firmware reporting the same return twice would look like this). radar/ holds
    the current scan (time 0) and radar_5frames/ all 5; both radar folders get the radar calib and labels.
    """
    write_points(layout.lidar_bin(frame), np.repeat(data.lidar, 2, axis=0))
    for path, sensor in ((layout.lidar_calib(frame), "lidar"), (layout.radar_calib(frame, 1), "radar"),
                         (layout.radar_calib(frame, 5), "radar")):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(calib_text[sensor])
    write_points(layout.radar_bin(frame, 1), data.radar[data.radar[:, 6] == 0])
    write_points(layout.radar_bin(frame, 5), data.radar)
    for sensor in ("lidar", "radar", "radar_5frames"):
        write_labels(Path(layout.root) / sensor / "training" / "label_2" / f"{frame}.txt", data.labels)
    T_map_cam = T_MAP_ODOM @ data.T_odom_cam
    write_pose(layout.pose(frame), {"odomToCamera": data.T_odom_cam, "mapToCamera": T_map_cam,
                                    "UTMToCamera": T_UTM_MAP @ T_map_cam})
