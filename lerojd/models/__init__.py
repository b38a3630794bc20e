"""Detectors in pure PyTorch. PointPillars (VoD / OpenPCDet configuration) with an anchor head.

    cfg = load_model_config("config/models/pointpillars.yaml", scale="small")
    model = build_detector(cfg)
    preds = model(collate(samples)); loss, parts = model.loss(preds, batch); dets = model.decode(preds)
"""

from lerojd.models.batch import batch_to, collate
from lerojd.models.config import AnchorClass, ModelConfig, load_model_config
from lerojd.models.pointpillars import Detector, build_detector

__all__ = ["AnchorClass", "Detector", "ModelConfig", "batch_to", "build_detector", "collate", "load_model_config"]
