"""Voxel R-CNN (Deng et al., AAAI 2021) in pure PyTorch, OpenPCDet's 3-class KITTI configuration
(docs/voxel_rcnn.md). `lerojd.models.registry` maps the detector name "voxel_rcnn" to this package."""

from lerojd import lazy_exports

_EXPORTS = {"VoxelRCNNConfig": "lerojd.models.voxel_rcnn.config", "PoolGroup": "lerojd.models.voxel_rcnn.config",
            "Detector": "lerojd.models.voxel_rcnn.detector"}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
