"""Voxel R-CNN (Deng et al., AAAI 2021) in pure PyTorch, OpenPCDet's 3-class KITTI configuration
(docs/voxel_rcnn.md). `lerojd.models.registry` maps the detector name "voxel_rcnn" to this package."""

from lerojd.models.voxel_rcnn.config import PoolGroup, VoxelRCNNConfig
from lerojd.models.voxel_rcnn.detector import Detector

CONFIG = VoxelRCNNConfig  # lerojd.models.registry: this package's config class

__all__ = ["CONFIG", "Detector", "PoolGroup", "VoxelRCNNConfig"]
