"""KITTI/VoD AP per region (entire, corridor, sr, mr): the public API, implemented in `lerojd.evaluation`.

`evaluate(gt, predictions, regions=DEFAULT_REGIONS, recall_points=11, iou=VOD_IOU, min_height=40.0)`
returns {region: {class: {"3d": AP, "bev": AP}, "mAP": {"3d": .., "bev": ..}}} in percent.
"""

from lerojd.evaluation import (
    DEFAULT_REGIONS,
    KITTI_IOU,
    VOD_IOU,
    Region,
    evaluate,
    iou_set,
    regions_from_config,
)
from lerojd.evaluation.protocol import load_regions_file

__all__ = [
    "DEFAULT_REGIONS", "KITTI_IOU", "VOD_IOU", "Region", "evaluate", "iou_set", "load_regions_file",
    "regions_from_config",
]
