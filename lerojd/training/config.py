"""The typed training configuration (`config/train/{small,paper}.yaml`) and its strict YAML loader.

Defaults here are the paper scale (docs/protocol.md, section 4; paper
Sec. 4.1 "Training"); a YAML file sets any subset of the keys. Unknown keys, at any nesting level, are a
`ConfigError` naming the key and the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from lerojd.config import ConfigFile
from lerojd.data.augment import AugmentConfig
from lerojd.data.features import AssemblyConfig
from lerojd.errors import ConfigError
from lerojd.runtime.precision import PRECISIONS
from lerojd.training.schedule import ScheduleConfig

STAGES = ("first", "refine")  # a first stage (or an SSTM) and an MSTM refinement stage
SELECT_REGIONS = ("entire", "corridor", "sr", "mr")  # evaluator regions usable for model selection
SELECT_KINDS = ("3d", "bev")


@dataclass(frozen=True)
class TrainConfig(ConfigFile):
    """Optimiser, schedule, stopping rule, augmentation and data assembly of one training."""

    WHERE: ClassVar[str] = "train config"
    FILE_KIND: ClassVar[str] = "train config"

    batch_size: int = 8  # frames per optimiser step; release 8
    eval_batch_size: int = 8  # frames per forward pass when predicting val / test
    max_epochs_first: int = 125  # epoch limit of a first stage or an SSTM (paper Sec. 4.1: 125)
    max_epochs_refine: int = 30  # epoch limit of each MSTM refinement stage (paper Sec. 4.1: 30)
    patience: int = 25  # early stopping: stop after this many epochs without a better val metric ...
    min_epochs: int = 50  # ... but never before this many epochs (past the one-cycle warm-up); our choice
    # Val (epoch selection) from this share of a stage's epoch limit on: first validated epoch
    # max(1, ceil(val_from * max_epochs)). 0: every epoch (paper scale); earlier epochs cannot be selected.
    val_from: float = 0.0
    select_region: str = "entire"  # evaluator region of the selection metric: entire, corridor, sr, mr
    select_kind: str = "3d"  # "3d" or "bev" mAP of that region (VoD IoU set 0.5 / 0.25 / 0.25)
    weight_decay: float = 0.01  # decoupled (AdamW-style) weight decay, as OpenPCDet's OptimWrapper; 0.01
    beta2: float = 0.99  # Adam beta2 (OpenPCDet adam_onecycle: 0.99); beta1 follows the schedule
    grad_clip: float = 10.0  # max global gradient norm; release 10
    drop_last: bool = False  # drop a last, smaller training batch (OpenPCDet: False)
    cache_frames: bool = False  # keep assembled clouds in memory (mini-VoD: true; VoD: false)
    num_workers: int = 0  # DataLoader worker processes (0: load in the training process)
    deterministic: bool = True  # torch.use_deterministic_algorithms (identical runs on CPU)
    ema_decay: float = 0.0  # EMA of the weights for val / test / outputs (lerojd.training.ema); 0: off (paper)
    # detector forward in "bf16" autocast or "fp32"; "auto": bf16 where fast (lerojd.runtime.precision)
    precision: str = "auto"
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)  # adapted one-cycle (lerojd.training.schedule)
    augment: AugmentConfig = field(default_factory=AugmentConfig)  # x-flip and scaling (lerojd.data.augment)
    data: AssemblyConfig = field(default_factory=AssemblyConfig)  # radar scans, FOV filter (lerojd.data.dataset)

    def __post_init__(self):
        for name in ("batch_size", "eval_batch_size", "max_epochs_first", "max_epochs_refine", "patience",
                     "min_epochs"):
            if getattr(self, name) < 1:
                raise ValueError(f"key {name!r} must be >= 1, got {getattr(self, name)}")
        if self.select_region not in SELECT_REGIONS:
            raise ValueError(f"key 'select_region': {self.select_region!r} is not one of "
                             f"{', '.join(SELECT_REGIONS)}")
        if self.select_kind not in SELECT_KINDS:
            raise ValueError(f"key 'select_kind': {self.select_kind!r} is not 3d or bev")
        if self.precision not in PRECISIONS:
            raise ValueError(f"key 'precision': {self.precision!r} is not one of {', '.join(PRECISIONS)}")
        if not 0.0 <= self.val_from <= 1.0:
            raise ValueError(f"key 'val_from' must be in [0, 1], got {self.val_from}")
        if not 0.0 <= self.ema_decay < 1.0:
            raise ValueError(f"key 'ema_decay' must be in [0, 1), got {self.ema_decay}")
        if self.num_workers < 0 or self.grad_clip <= 0 or self.weight_decay < 0:
            raise ValueError("num_workers >= 0, grad_clip > 0 and weight_decay >= 0 are required")

    def max_epochs(self, stage: str) -> int:
        if stage not in STAGES:
            raise ConfigError(f"unknown stage {stage!r}; expected one of {', '.join(STAGES)}")
        return self.max_epochs_first if stage == "first" else self.max_epochs_refine

    def first_val_epoch(self, max_epochs: int) -> int:
        """The first epoch (counted from 1) that is validated, and so can be selected, in a stage of
        `max_epochs` epochs."""
        return min(max_epochs, max(1, math.ceil(self.val_from * max_epochs)))



def load_train_config(path: str | Path) -> TrainConfig:
    """Read a train config YAML (a mapping of TrainConfig keys) into a validated TrainConfig."""
    return TrainConfig.load(path)
