"""DSVT-P (Dynamic Sparse Voxel Transformer, pillar mode) with a CenterHead, in pure PyTorch (docs/dsvt.md).

One module per stage: `config` (DSVTConfig), `vfe` (dynamic pillar VFE), `sets` (window and set partitions,
pooling index), `attention` (set attention, encoder layer, attention pooling), `transformer` (the DSVT
backbone), `bev_backbone` (BaseBEVResBackbone), `center_targets` and `center_head` (CenterHead maps, targets,
losses, decoding) and `detector` (the assembly). `lerojd.models.registry` maps "dsvt_p" here.
"""

from lerojd.models.dsvt.config import DSVTConfig
from lerojd.models.dsvt.detector import Detector

CONFIG = DSVTConfig  # lerojd.models.registry: this package's config class

__all__ = ["CONFIG", "DSVTConfig", "Detector"]
