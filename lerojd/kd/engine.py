"""What the training engine needs to train a distilled student (`RunSpec.kd`, `lerojd train --kd-config`).

A student run is an ordinary first-stage training on its own modality (radar) with, in addition:
- the teacher's cloud of each training frame (`teacher_assembler`, passed to the train split's
  `DetectionDataset`, so that it gets the student's augmentation draw) and `collate_with_teacher`;
- the step loss of a `Distiller` instead of `Detector.loss`; the distiller's parameters (the feature
  adapter) join the optimiser, its state the checkpoints, so that a resumed run stays exact;
- the KD config in the resolved config (its digest) and the teacher's files in the resume key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from lerojd.data.dataset import AssemblyConfig, FrameAssembler, load_index_set, modality_sensors
from lerojd.data.vod import VodLayout
from lerojd.errors import ConfigError
from lerojd.kd.config import KDConfig
from lerojd.kd.distill import Distiller
from lerojd.kd.teacher import Teacher
from lerojd.models.registry import DetectorConfig


@dataclass(frozen=True)
class KDSpec:
    """The teacher of a distilled student and how it teaches."""

    config: KDConfig  # variant, loss weights, thresholds (config/kd/*.yaml)
    teacher_weights: Path  # a lerojd checkpoint of the teacher (its SSTM weights)
    teacher_modality: str  # the modality the teacher was trained on and sees here: "L" or "RL" (or "R")
    teacher_thin: Path | None = None  # the teacher's thinned lidar index set (its data configuration)
    teacher_base: Path | None = None  # the teacher's base lidar index set; None: the run's `base`

    def __post_init__(self):
        modality_sensors(self.teacher_modality)  # a ConfigError for an unknown modality

    def resolved(self) -> dict:
        """The KD part of a run's resolved config (hashed into its config digest)."""
        return {"config": self.config.to_dict(), "teacher_modality": self.teacher_modality}

    def input_files(self) -> list[Path | None]:
        """The files besides the run's own whose bytes decide the result (for the resume key)."""
        return [self.teacher_weights, self.teacher_thin, self.teacher_base]


def teacher_assembler(kd: KDSpec | None, layout: VodLayout, data: AssemblyConfig,
                      run_base: Path | None) -> FrameAssembler | None:
    """The teacher's frame assembler (its modality, base and thinned lidar), or None without a teacher."""
    if kd is None or not kd.config.needs_teacher:
        return None
    base = kd.teacher_base if kd.teacher_base is not None else run_base
    use_lidar, _ = modality_sensors(kd.teacher_modality)
    if use_lidar and base is None:
        raise ConfigError(f"teacher modality {kd.teacher_modality} needs the base lidar index set (--base)")
    return FrameAssembler(layout, kd.teacher_modality, base=load_index_set(base) if use_lidar else None,
                          thin=load_index_set(kd.teacher_thin), config=data)


def build_distiller(kd: KDSpec | None, student: DetectorConfig, device: torch.device | str,
                    precision: str = "fp32") -> Distiller | None:
    """The student's KD objective on `device` (its frozen teacher loaded from kd.teacher_weights and run at
    the student's resolved `precision`, "fp32" or "bf16"), or None without KD."""
    if kd is None:
        return None
    teacher = None
    if kd.config.needs_teacher:
        teacher = Teacher.from_checkpoint(kd.teacher_weights, bn_eval=kd.config.teacher_bn_eval,
                                          modality=kd.teacher_modality, device=device)
        teacher.model.precision = precision
    return Distiller(kd.config, student, teacher).to(device)
