"""Tensor kernels shared by the detector and the evaluator (rotated BEV overlap, ...)."""

from lerojd.ops.rotated_iou import (
    bev_corners,
    bev_from_sensor_boxes,
    candidate_pairs,
    iou_from_intersection,
    quad_intersection_area,
    rotated_intersection_bev,
    rotated_intersection_bev_aligned,
    rotated_iou_bev,
    rotated_iou_bev_aligned,
)

__all__ = [
    "bev_corners",
    "bev_from_sensor_boxes",
    "candidate_pairs",
    "iou_from_intersection",
    "quad_intersection_area",
    "rotated_intersection_bev",
    "rotated_intersection_bev_aligned",
    "rotated_iou_bev",
    "rotated_iou_bev_aligned",
]
