"""Which detector a model config describes, and how to build it.

A model YAML may name its detector with a top-level `detector:` key (default `pointpillars`, so every
existing config and checkpoint keeps working). Each detector has, in DETECTORS,

    a config   a frozen dataclass in a torch-free module, with a class attribute DETECTOR (its registry
               name), `to_dict()` (plain values, with "detector": DETECTOR), `from_dict(d)` (its inverse; a
               dict without "detector" is accepted) and `from_yaml(merged_dict, where)` (validates, raises
               ConfigError): reading and checking a config never loads torch (the workflow does it while it
               plans)
    Detector   in its detector module, an nn.Module(cfg) with forward(batch) -> dict (incl. "bev_features"),
               loss(preds, batch) -> (scalar, parts), weighted_loss(preds, gt_boxes, lambda_cls, lambda_reg)
               -> (scalar, parts as tensors) (the same loss with its classification and regression terms
               scaled, lerojd.kd's L_cls and L_reg), decode(preds) -> list of per-frame dicts, and a
               `precision` attribute ("fp32" | "bf16", lerojd.runtime.precision)

The KD variants each detector can train are in lerojd/kd/terms.py (torch-free, read while planning).

Modules are imported lazily, so a detector's dependencies load only when it is used.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, ClassVar, Protocol

import yaml

from lerojd.errors import ConfigError
from lerojd.io import safe_load_yaml


class DetectorConfig(Protocol):
    """What every detector's config offers (the contract above; torch-free)."""

    DETECTOR: ClassVar[str]
    class_names: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]: ...


class Detector(Protocol):
    """What every detector's nn.Module offers to the training engine, prediction and KD (the contract above).
    Typing only: the engines call these, whichever detector the registry built."""

    cfg: Any
    precision: str

    def __call__(self, batch: dict[str, Any]) -> dict[str, Any]: ...

    def loss(self, preds: dict[str, Any], batch: dict[str, Any]) -> tuple[Any, dict[str, float]]: ...

    def weighted_loss(self, preds: dict[str, Any], gt_boxes: Any, lambda_cls: float,
                      lambda_reg: float) -> tuple[Any, dict[str, Any]]: ...

    def decode(self, preds: dict[str, Any]) -> list[dict[str, Any]]: ...


DETECTORS = {  # name -> (config module, config class, detector module)
    "pointpillars": ("lerojd.models.pointpillars.config", "ModelConfig", "lerojd.models.pointpillars.detector"),
    "dsvt_p": ("lerojd.models.dsvt.config", "DSVTConfig", "lerojd.models.dsvt.detector"),
    "voxel_rcnn": ("lerojd.models.voxel_rcnn.config", "VoxelRCNNConfig", "lerojd.models.voxel_rcnn.detector"),
}
DEFAULT_DETECTOR = "pointpillars"


def _entry(name: str, where: str) -> tuple[str, str, str]:
    if name not in DETECTORS:
        raise ConfigError(f"{where}: unknown detector {name!r}; known: {sorted(DETECTORS)}")
    return DETECTORS[name]


def config_class(name: str, where: str = "model config") -> Any:
    """The config dataclass of detector `name` (torch-free)."""
    module, cls, _ = _entry(name, where)
    return getattr(importlib.import_module(module), cls)


def detector_module(name: str, where: str = "model config") -> Any:
    """The module of detector `name` that holds its `Detector` (loads torch)."""
    return importlib.import_module(_entry(name, where)[2])


def model_config_from_dict(d: dict[str, Any], where: str = "model config") -> Any:
    """A config's `to_dict()` (a checkpoint's "model_config") -> the config of its detector."""
    name = str(d.get("detector", DEFAULT_DETECTOR))  # checkpoints written before the registry: PointPillars
    return config_class(name, where).from_dict(d)


def build_detector(cfg: Any) -> Any:
    """The detector module's nn.Module for `cfg`."""
    return detector_module(cfg.DETECTOR).Detector(cfg)


def load_model_config(path: str | Path, scale: str) -> Any:
    """Read `path` (optional `detector`, a `base` block and per-scale overrides) -> the config of `scale`."""
    path = Path(path)
    try:
        doc = safe_load_yaml(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: cannot read the model config: {err}") from None
    if not isinstance(doc, dict) or not {"base", "scales"} <= set(doc) <= {"detector", "base", "scales"}:
        raise ConfigError(f"{path}: expected the top-level keys 'base' and 'scales' (and optionally 'detector')")
    name = str(doc.get("detector", DEFAULT_DETECTOR))
    config = config_class(name, where=f"{path}: key 'detector'")
    scales = doc["scales"] or {}
    if scale not in scales:
        raise ConfigError(f"{path}: unknown scale {scale!r}; known: {sorted(scales)}")
    merged = {**(doc["base"] or {}), **(scales[scale] or {})}
    return config.from_yaml(merged, where=f"{path} (scale {scale!r})")
