"""Detectors in pure PyTorch: PointPillars (VoD / OpenPCDet configuration) with an anchor head, and the
detectors of `lerojd.models.registry` (a model YAML's `detector:` key picks one).

    cfg = load_model_config("config/models/pointpillars.yaml", scale="small")
    model = build_detector(cfg)
    preds = model(collate(samples)); loss, parts = model.loss(preds, batch); dets = model.decode(preds)
"""

from lerojd.models.batch import batch_to, collate
from lerojd.models.config import AnchorClass, ModelConfig
from lerojd.models.pointpillars import Detector
from lerojd.models.registry import DETECTORS, build_detector, load_model_config, model_config_from_dict

__all__ = ["DETECTORS", "AnchorClass", "Detector", "ModelConfig", "batch_to", "build_detector", "collate",
           "load_model_config", "model_config_from_dict"]
