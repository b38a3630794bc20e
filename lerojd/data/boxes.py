"""3D boxes between the KITTI camera frame (labels on disk) and a sensor frame (training, detection).

Sensor-frame box layout, float (N, 7): (x, y, z, l, w, h, yaw) with (x, y, z) the box centre in m,
l along the heading, w across it, h vertical, yaw the heading about the sensor's z axis in rad
(x forward, y left, z up: the lidar and radar frames of VoD).

VoD's labels (docs/vod.md, section 4) give, in the camera frame, the bottom centre `loc`, dims (h, w, l) and
`ry`; but the box they describe is upright in the *lidar* frame: its bottom centre is `loc` moved into the
lidar frame, it extends h upwards along the lidar's z axis, and it is rotated by ry about the lidar's -z axis,
with ry = 0 facing lidar -y (lidar yaw = -(ry + pi/2)). VoD's camera is pitched about 6.9 deg against the
lidar, so a box is not upright in the camera frame. A box is then carried into the target sensor frame
(radar): its centre exactly, its heading as the direction of the box's length axis projected onto the
sensor's xy plane. The radar's z axis is 0.5 deg off the lidar's on VoD; `sensor_to_camera` undoes that
projection exactly (the heading in the lidar frame is the one whose image lies in the vertical plane of the
sensor-frame yaw), so the round trip camera -> sensor -> camera is exact to float precision.
"""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import transform_points


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles in rad wrapped into (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle, dtype=np.float64)))


def _lift(h: np.ndarray) -> np.ndarray:
    """(N, 3) offsets (0, 0, h/2) along the lidar's z axis, from the bottom centre to the centre."""
    return np.stack([np.zeros_like(h), np.zeros_like(h), h / 2], axis=1)


def camera_to_sensor(loc: np.ndarray, dims_hwl: np.ndarray, ry: np.ndarray, T_cam_lidar: np.ndarray,
                     T_sensor_lidar: np.ndarray | None = None) -> np.ndarray:
    """Camera-frame label boxes -> sensor-frame boxes (N, 7) float32 (centre, l w h, yaw).

    loc (N, 3) bottom centres and dims_hwl (N, 3) in m, ry (N,) in rad, as the label file gives them;
    T_cam_lidar (4, 4) the frame in which VoD's boxes are upright; T_sensor_lidar (4, 4) lidar -> target
    frame (None: boxes in the lidar frame).
    """
    loc = np.asarray(loc, dtype=np.float64).reshape(-1, 3)
    h, w, l = (np.asarray(dims_hwl, dtype=np.float64).reshape(-1, 3).T)
    yaw_lidar = -(np.asarray(ry, dtype=np.float64).reshape(-1) + np.pi / 2)
    T = np.eye(4) if T_sensor_lidar is None else np.asarray(T_sensor_lidar, dtype=np.float64)
    centre_lidar = transform_points(np.linalg.inv(T_cam_lidar), loc) + _lift(h)
    centre = transform_points(T, centre_lidar)
    heading = np.stack([np.cos(yaw_lidar), np.sin(yaw_lidar), np.zeros_like(yaw_lidar)], axis=1) @ T[:3, :3].T
    yaw = np.arctan2(heading[:, 1], heading[:, 0])
    return np.column_stack([centre, l, w, h, yaw]).astype(np.float32)


def sensor_to_camera(boxes: np.ndarray, T_cam_lidar: np.ndarray, T_sensor_lidar: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sensor-frame boxes (N, 7) -> camera-frame (loc bottom centre (N, 3), dims_hwl (N, 3), ry (N,)).

    The exact inverse of `camera_to_sensor` with the same two transforms.
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    T = np.eye(4) if T_sensor_lidar is None else np.asarray(T_sensor_lidar, dtype=np.float64)
    l, w, h, yaw = boxes[:, 3], boxes[:, 4], boxes[:, 5], boxes[:, 6]
    centre_lidar = transform_points(np.linalg.inv(T), boxes[:, :3])
    loc = transform_points(T_cam_lidar, centre_lidar - _lift(h))
    # The lidar heading (cos t, sin t, 0) whose image R @ (cos t, sin t, 0) lies in the sensor's vertical
    # plane through the yaw direction d: orthogonal to that plane's normal n, on d's side.
    R = T[:3, :3]
    d = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=1) @ R  # rows: R^T d
    n = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros_like(yaw)], axis=1) @ R  # rows: R^T n
    yaw_lidar = np.arctan2(-n[:, 0], n[:, 1])
    flip = d[:, 0] * np.cos(yaw_lidar) + d[:, 1] * np.sin(yaw_lidar) < 0
    yaw_lidar = yaw_lidar + np.pi * flip
    return loc, np.column_stack([h, w, l]), _wrap(-yaw_lidar - np.pi / 2)


def box_corners(boxes: np.ndarray) -> np.ndarray:
    """Sensor-frame boxes (N, 7) -> corners (N, 8, 3): bottom face counter-clockwise, then the top face."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    signs = np.array(
        [[1, 1, -1], [-1, 1, -1], [-1, -1, -1], [1, -1, -1], [1, 1, 1], [-1, 1, 1], [-1, -1, 1], [1, -1, 1]],
        dtype=np.float64,
    ) / 2
    local = signs[None] * boxes[:, None, 3:6]
    c, s = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    rot = np.stack([np.stack([c, -s, np.zeros_like(c)], -1), np.stack([s, c, np.zeros_like(c)], -1),
                    np.tile([0.0, 0.0, 1.0], (len(boxes), 1))], axis=1)  # (N, 3, 3)
    return np.einsum("nij,nkj->nki", rot, local) + boxes[:, None, :3]


def points_in_boxes(xyz: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Bool (N_points, N_boxes): point inside a sensor-frame box (faces inclusive)."""
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    d = xyz[:, None, :] - boxes[None, :, :3]
    c, s = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    local_x = d[..., 0] * c + d[..., 1] * s
    local_y = -d[..., 0] * s + d[..., 1] * c
    return (
        (np.abs(local_x) <= boxes[:, 3] / 2) & (np.abs(local_y) <= boxes[:, 4] / 2)
        & (np.abs(d[..., 2]) <= boxes[:, 5] / 2)
    )


def label_boxes_in_radar(labels, calib) -> np.ndarray:
    """Radar-frame boxes (N, 7) float32 of `labels` (a `lerojd.data.vod.Labels`), with the frame's
    `lerojd.data.calib.FrameCalib`: VoD's boxes are upright in that frame's lidar (module docstring)."""
    return camera_to_sensor(labels.loc, labels.dims_hwl, labels.ry, calib.T_cam_lidar,
                            calib.T_radar_lidar).reshape(-1, 7)


def radar_boxes_to_camera(boxes: np.ndarray, calib) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Radar-frame boxes (N, 7) -> the label fields (loc, dims_hwl, ry) with the frame's `FrameCalib`."""
    return sensor_to_camera(boxes, calib.T_cam_lidar, calib.T_radar_lidar)
