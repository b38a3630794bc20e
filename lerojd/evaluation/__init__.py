"""KITTI/VoD 3D and BEV AP with regions entire / corridor / sr / mr: the VoD devkit's numbers, vectorised.

protocol.py  regions and IoU sets (config parsing);  overlaps.py  per-frame BEV / 3D overlaps;
matching.py  ignore flags, greedy matching, PR thresholds, AP;  core.py  `evaluate` (= `prepare`, the
checks and overlaps, then `score`, the matching per region and class).
"""

from lerojd.evaluation.core import evaluate
from lerojd.evaluation.protocol import (
    DEFAULT_REGIONS,
    KITTI_IOU,
    VOD_IOU,
    Region,
    iou_set,
    regions_from_config,
)

__all__ = ["DEFAULT_REGIONS", "KITTI_IOU", "VOD_IOU", "Region", "evaluate", "iou_set", "regions_from_config"]
