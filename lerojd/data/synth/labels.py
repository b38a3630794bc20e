"""KITTI labels of a mini-VoD frame, in the camera frame, as VoD annotates them.

An actor is labelled when its box centre lies within 50 m of the lidar (planar), projects into the camera
image in front of the camera, and the lidar sees it (at least one ray hits it first): VoD annotates
objects within 50 m inside the camera's field of view (docs/vod.md, section 4).
The 2D box is the projection of the box's 3D corners through P2, clipped to the image; far and small
objects get boxes lower than the 40 px the evaluation requires, as in VoD. Occlusion follows the lidar:
the share of the rays that would hit the actor alone that hit it first (>= 0.7: 0, >= 0.3: 1, else 2).
`truncated` is 0 (VoD leaves the field unused) and the 16th column is 1, as VoD writes.
"""

from __future__ import annotations

import numpy as np

from lerojd.data.boxes import box_corners, camera_to_sensor, sensor_to_camera
from lerojd.data.calib import IMAGE_SIZE, project_to_image, transform_points
from lerojd.data.vod import Labels

MAX_LABEL_RANGE = 50.0  # m, planar distance from the lidar
OCCLUSION_THRESHOLDS = (0.7, 0.3)  # visible share at or above which an actor is level 0, level 1


def image_boxes(boxes_lidar: np.ndarray, T_cam_lidar: np.ndarray, P2: np.ndarray,
                image_size: tuple[int, int] = IMAGE_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """2D boxes (N, 4) left top right bottom in px of lidar-frame boxes (N, 7), their 8 corners projected through
    P2 and clipped to the image, and whether all 8 corners lie at least 0.1 m in front of the camera (N,) bool."""
    corners = transform_points(T_cam_lidar, box_corners(boxes_lidar).reshape(-1, 3))
    uv, depth = project_to_image(corners, P2)
    uv, depth = uv.reshape(-1, 8, 2), depth.reshape(-1, 8)
    width, height = image_size
    bbox = np.column_stack([
        np.clip(uv[..., 0].min(axis=1), 0, width - 1), np.clip(uv[..., 1].min(axis=1), 0, height - 1),
        np.clip(uv[..., 0].max(axis=1), 0, width - 1), np.clip(uv[..., 1].max(axis=1), 0, height - 1),
    ])
    return bbox, (depth >= 0.1).all(axis=1)


def occlusion_level(visible: np.ndarray, footprint: np.ndarray) -> np.ndarray:
    """(N,) int 0 / 1 / 2 from the visible share of each actor's lidar footprint."""
    share = visible / np.maximum(footprint, 1)
    return np.where(share >= OCCLUSION_THRESHOLDS[0], 0, np.where(share >= OCCLUSION_THRESHOLDS[1], 1, 2))


def frame_labels(boxes_world: np.ndarray, names: np.ndarray, visible: np.ndarray, footprint: np.ndarray,
                 T_ego_world: np.ndarray, T_cam_ego: np.ndarray, T_ego_lidar: np.ndarray,
                 P2: np.ndarray) -> tuple[Labels, np.ndarray]:
    """Labels of one frame and the indices (K,) of the labelled actors.

    boxes_world (A, 7) actor boxes in the world frame; names (A,); visible, footprint (A,) lidar rays.
    Boxes go world -> ego (upright, yaw only) -> the label fields as VoD defines them, upright in the lidar
    frame (lerojd/data/boxes.py); the 2D box is the projection of that labelled box's corners, as VoD computes it.
    """
    yaw_ego = np.arctan2(T_ego_world[1, 0], T_ego_world[0, 0])
    boxes = np.column_stack([transform_points(T_ego_world, boxes_world[:, :3]), boxes_world[:, 3:6],
                             boxes_world[:, 6] + yaw_ego]).reshape(-1, 7)
    centre_lidar = transform_points(np.linalg.inv(T_ego_lidar), boxes[:, :3])
    T_cam_lidar = T_cam_ego @ T_ego_lidar
    loc, dims, ry = sensor_to_camera(boxes, T_cam_lidar, T_ego_lidar)
    bbox, in_front = image_boxes(camera_to_sensor(loc, dims, ry, T_cam_lidar), T_cam_lidar, P2)
    centre_cam = transform_points(T_cam_ego, boxes[:, :3])
    uv, depth = project_to_image(centre_cam, P2)
    width, height = IMAGE_SIZE
    with np.errstate(invalid="ignore"):
        in_image = (depth > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & (uv[:, 1] < height)
    keep = np.nonzero(in_image & in_front & (np.hypot(centre_lidar[:, 0], centre_lidar[:, 1]) <= MAX_LABEL_RANGE)
                      & (visible > 0))[0]
    alpha = np.angle(np.exp(1j * (ry - np.arctan2(loc[:, 0], loc[:, 2]))))  # observation angle, KITTI
    n = len(keep)
    labels = Labels(
        name=np.asarray(names, dtype=object)[keep], truncated=np.zeros(n),
        occluded=occlusion_level(visible, footprint)[keep].astype(np.int64), alpha=alpha[keep], bbox=bbox[keep],
        dims_hwl=dims[keep], loc=loc[keep], ry=np.angle(np.exp(1j * ry[keep])), score=np.ones(n),
    )
    return labels, keep
