"""Detectors in pure PyTorch: PointPillars (VoD / OpenPCDet configuration) with an anchor head, and the
detectors of `lerojd.models.registry` (a model YAML's `detector:` key picks one).

    cfg = load_model_config("config/models/pointpillars.yaml", scale="small")
    model = build_detector(cfg)
    preds = model(collate(samples)); loss, parts = model.loss(preds, batch); dets = model.decode(preds)
"""

from lerojd import lazy_exports

_EXPORTS = {
    "batch_to": "lerojd.models.parts.batch", "collate": "lerojd.models.parts.batch",
    "AnchorClass": "lerojd.models.parts.config_io", "ModelConfig": "lerojd.models.pointpillars.config",
    **dict.fromkeys(("DETECTORS", "Detector", "DetectorConfig", "build_detector", "load_model_config",
                     "model_config_from_dict"),
                    "lerojd.models.registry"),
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)  # the configs and the registry load without torch
__all__ = sorted(_EXPORTS)
