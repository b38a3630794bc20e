"""Tensor kernels shared by the detector and the evaluator (rotated BEV overlap, ...)."""

from lerojd.ops.rotated_iou import *  # noqa: F403  (the public names are rotated_iou.__all__)
from lerojd.ops.rotated_iou import __all__  # noqa: F401
