"""The frozen teacher, the student's feature adapter, and batches that carry the teacher's cloud.

The release fed its teacher un-augmented clouds, so teacher and student maps did not line up on flipped or
scaled frames (docs/deviations.md, section 1.4); here the dataset applies one draw to both clouds.

The teacher's outputs are recomputed at every training step, under `no_grad`, on the teacher cloud of
the very frame the student sees (same flip and scale draw: `DetectionDataset(teacher=...)`). Caching them
per (frame, augmentation draw) would need every epoch's draws ahead of time and a store of B x (C, H, W)
maps per step; the recomputation is exact, costs one forward pass without backward, and keeps a resumed
run identical to an uninterrupted one without any extra state.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from torch import Tensor, nn

from lerojd.errors import ConfigError
from lerojd.models import Detector, build_detector, collate, model_config_from_dict
from lerojd.models.registry import DetectorConfig
from lerojd.training import checkpoint

MODEL_KEYS = ("frame", "points", "gt_boxes", "gt_labels")  # the sample keys the detector's collate takes


class Teacher:
    """A frozen detector: parameters without gradients, never in the optimiser, never saved with the student.

    `bn_eval=True` (default) runs the whole network in eval mode: BatchNorm uses its running statistics
    and the pillariser its eval pillar limit, as at inference. `bn_eval=False` (the release's
    TEACHER_MODE: train, docs/distillation.md, section 5) normalises with each batch's statistics instead,
    without tracking them, so that the running statistics (and every other buffer) of the teacher never
    change.
    """

    def __init__(self, model: Detector, bn_eval: bool = True):
        self.model, self.bn_eval = model, bn_eval
        model.requires_grad_(False)
        model.eval()
        if not bn_eval:
            for module in model.modules():
                if isinstance(module, nn.modules.batchnorm._BatchNorm):
                    module.track_running_stats = False  # batch statistics, buffers left as they are
                    module.train()
            model.vfe.train()  # PillarVFE picks batch statistics by its own training flag

    @property
    def config(self) -> DetectorConfig:
        return self.model.cfg

    @classmethod
    def from_checkpoint(cls, path: str | Path, bn_eval: bool = True, modality: str | None = None,
                        device: torch.device | str = "cpu") -> Teacher:
        """The detector of a lerojd checkpoint (loaded with weights_only=True), frozen, on `device`.

        `modality`, if given, must be the modality the checkpoint was trained on (its run record).
        """
        ckpt = checkpoint.load(path)
        trained_on = ckpt.get("run", {}).get("modality")
        if modality is not None and trained_on is not None and trained_on != modality:
            raise ConfigError(f"{path}: the teacher was trained on {trained_on}, not on --teacher-modality "
                              f"{modality}")
        model = build_detector(model_config_from_dict(ckpt["model_config"], where=str(path)))
        model.load_state_dict(ckpt["model"])
        return cls(model.to(device), bn_eval=bn_eval)

    @torch.no_grad()
    def __call__(self, batch: dict[str, Any]) -> dict[str, Tensor]:
        """The teacher's head maps and BEV features of batch["teacher_points"] (Detector.forward layout)."""
        return self.model({"points": batch["teacher_points"], "frames": batch["frames"]})

    @torch.no_grad()
    def detections(self, preds: dict[str, Tensor]) -> list[dict[str, Tensor]]:
        """Post-processed detections per frame (score threshold, NMS; the direction classifier applied)."""
        return self.model.decode(preds)


class FeatureAdapter(nn.Sequential):
    """phi of feature-KD: 1x1 conv (no bias) + BatchNorm + ReLU, student channels -> teacher channels.

    Xavier-initialised as SparseKD's adapter blocks; BN eps and momentum as the detector's.
    (B, C_student, H, W) -> (B, C_teacher, H, W).
    """

    def __init__(self, in_channels: int, out_channels: int, bn_eps: float = 1e-3, bn_momentum: float = 0.01):
        conv = nn.Conv2d(in_channels, out_channels, 1, bias=False)
        nn.init.xavier_uniform_(conv.weight)
        super().__init__(conv, nn.BatchNorm2d(out_channels, eps=bn_eps, momentum=bn_momentum), nn.ReLU())


def collate_with_teacher(samples: list[dict]) -> dict[str, Any]:
    """The detector's batch of the samples, plus "teacher_points" (sum M, 10): each sample's
    `teacher_points` with its sample index in column 0 (the layout of "points")."""
    batch = collate([{k: s[k] for k in MODEL_KEYS} for s in samples])
    missing = [s["frame"] for s in samples if "teacher_points" not in s]
    if missing:
        raise ConfigError(f"frames {missing} have no teacher cloud (build the dataset with teacher=...)")
    batch["teacher_points"] = collate([{**{k: s[k] for k in MODEL_KEYS}, "points": s["teacher_points"]}
                                       for s in samples])["points"]
    return batch
