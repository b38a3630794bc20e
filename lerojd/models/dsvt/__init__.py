"""DSVT-P (Dynamic Sparse Voxel Transformer, pillar mode) with a CenterHead, in pure PyTorch (docs/dsvt.md).

One module per stage: `config` (DSVTConfig), `vfe` (dynamic pillar VFE), `sets` (window and set partitions,
pooling index), `attention` (set attention, encoder layer, attention pooling), `transformer` (the DSVT
backbone), `bev_backbone` (BaseBEVResBackbone), `center_targets` and `center_head` (CenterHead maps, targets,
losses, decoding) and `detector` (the assembly). `lerojd.models.registry` maps "dsvt_p" here.
"""

from lerojd import lazy_exports

_EXPORTS = {"DSVTConfig": "lerojd.models.dsvt.config", "Detector": "lerojd.models.dsvt.detector"}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = sorted(_EXPORTS)
