"""3D boxes between the KITTI camera frame (labels on disk) and a sensor frame (training, detection).

Sensor-frame box layout, float (N, 7): (x, y, z, l, w, h, yaw) with (x, y, z) the box centre in m,
l along the heading, w across it, h vertical, yaw the heading about the sensor's z axis in rad
(x forward, y left, z up: the lidar and radar frames of VoD). Camera-frame labels give the bottom
centre `loc`, dims (h, w, l) and `ry`, the rotation about camera y (pointing down): an object with
ry = 0 faces camera +x, so its heading vector in the camera frame is (cos ry, 0, -sin ry).
Conversions go through the full calibrated rotation, not an assumed axis permutation.
"""

from __future__ import annotations

import numpy as np

from lerojd.data.calib import transform_points


def camera_to_sensor(
    loc: np.ndarray, dims_hwl: np.ndarray, ry: np.ndarray, T_sensor_cam: np.ndarray
) -> np.ndarray:
    """Camera-frame label boxes -> sensor-frame boxes (N, 7) float32 (centre, l w h, yaw)."""
    loc = np.asarray(loc, dtype=np.float64).reshape(-1, 3)
    h, w, l = (np.asarray(dims_hwl, dtype=np.float64).reshape(-1, 3).T)
    ry = np.asarray(ry, dtype=np.float64).reshape(-1)
    centre_cam = loc - np.stack([np.zeros_like(h), h / 2, np.zeros_like(h)], axis=1)  # camera y points down
    centre = transform_points(T_sensor_cam, centre_cam)
    heading_cam = np.stack([np.cos(ry), np.zeros_like(ry), -np.sin(ry)], axis=1)
    heading = heading_cam @ T_sensor_cam[:3, :3].T
    yaw = np.arctan2(heading[:, 1], heading[:, 0])
    return np.column_stack([centre, l, w, h, yaw]).astype(np.float32)


def sensor_to_camera(
    boxes: np.ndarray, T_cam_sensor: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sensor-frame boxes (N, 7) -> camera-frame (loc bottom centre (N, 3), dims_hwl (N, 3), ry (N,))."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    centre_cam = transform_points(T_cam_sensor, boxes[:, :3])
    l, w, h, yaw = boxes[:, 3], boxes[:, 4], boxes[:, 5], boxes[:, 6]
    loc = centre_cam + np.stack([np.zeros_like(h), h / 2, np.zeros_like(h)], axis=1)
    heading = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=1) @ T_cam_sensor[:3, :3].T
    ry = np.arctan2(-heading[:, 2], heading[:, 0])
    return loc, np.column_stack([h, w, l]), ry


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
