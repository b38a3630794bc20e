"""Which detector a model config describes, and how to build it.

A model YAML may name its detector with a top-level `detector:` key (default `pointpillars`, so every
existing config and checkpoint keeps working). Each detector module exposes

    CONFIG     a frozen dataclass with a class attribute DETECTOR (its registry name), `to_dict()` (plain
               values, with "detector": DETECTOR), `from_dict(d)` (its inverse; a dict without "detector"
               is accepted) and `from_yaml(merged_dict, where)` (validates, raises ConfigError)
    Detector   an nn.Module(cfg) with forward(batch) -> dict (incl. "bev_features"),
               loss(preds, batch) -> (scalar, parts), weighted_loss(preds, gt_boxes, lambda_cls, lambda_reg)
               -> (scalar, parts as tensors) (the same loss with its classification and regression terms
               scaled, lerojd.kd's L_cls and L_reg), decode(preds) -> list of per-frame dicts, and a
               `precision` attribute ("fp32" | "bf16", lerojd.precision)

The KD variants each detector can train are in lerojd/kd_terms.py (torch-free, read while planning).

Modules are imported lazily, so a detector's dependencies load only when it is used.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import yaml

from lerojd.errors import ConfigError

DETECTORS = {
    "pointpillars": "lerojd.models.pointpillars",
    "dsvt_p": "lerojd.models.dsvt",
    "voxel_rcnn": "lerojd.models.voxel_rcnn",
}
DEFAULT_DETECTOR = "pointpillars"


def detector_module(name: str, where: str = "model config") -> Any:
    if name not in DETECTORS:
        raise ConfigError(f"{where}: unknown detector {name!r}; known: {sorted(DETECTORS)}")
    return importlib.import_module(DETECTORS[name])


def model_config_from_dict(d: dict[str, Any], where: str = "model config") -> Any:
    """A config's `to_dict()` (a checkpoint's "model_config") -> the config of its detector."""
    name = str(d.get("detector", DEFAULT_DETECTOR))  # checkpoints written before the registry: PointPillars
    return detector_module(name, where).CONFIG.from_dict(d)


def build_detector(cfg: Any) -> Any:
    """The detector module's nn.Module for `cfg`."""
    return detector_module(cfg.DETECTOR).Detector(cfg)


def load_model_config(path: str | Path, scale: str) -> Any:
    """Read `path` (optional `detector`, a `base` block and per-scale overrides) -> the config of `scale`."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the model config: {err}") from None
    if not isinstance(doc, dict) or not {"base", "scales"} <= set(doc) <= {"detector", "base", "scales"}:
        raise ConfigError(f"{path}: expected the top-level keys 'base' and 'scales' (and optionally 'detector')")
    name = str(doc.get("detector", DEFAULT_DETECTOR))
    module = detector_module(name, where=f"{path}: key 'detector'")
    scales = doc["scales"] or {}
    if scale not in scales:
        raise ConfigError(f"{path}: unknown scale {scale!r}; known: {sorted(scales)}")
    merged = {**(doc["base"] or {}), **(scales[scale] or {})}
    return module.CONFIG.from_yaml(merged, where=f"{path} (scale {scale!r})")
