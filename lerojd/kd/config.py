"""The typed knowledge-distillation configuration (`config/kd/{small,paper}.yaml`) and its strict loader.

Defaults are the paper's: the loss weights of its supplementary table "Weighting of knowledge distillation
losses", the label-KD score thresholds tau of the release (Car 0.6, Pedestrian 0.5, Cyclist 0.5) and a
teacher whose BatchNorm layers run in eval mode (the release ran its teacher in train mode; a config
option here). Unknown keys, at any nesting level, are a `ConfigError` naming the key and the file, as for
the train config.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from lerojd.config import ConfigFile
from lerojd.errors import ConfigError
from lerojd.kd.terms import VARIANT_TERMS, VARIANTS  # "init": the teacher's weights and the detection loss alone
from lerojd.training.config import STAGES, TrainConfig

# logit-KD regression's anchor sets (docs/deviations.md, section 4.1): the anchors the teacher scores >=
# logit_score_thresh, or the student's positive anchors of its target assignment (the release's)
LOGIT_REG_ANCHORS = ("teacher_confident", "student_positive")


@dataclass(frozen=True)
class KDWeights:
    """The lambdas of the joint loss (paper eq. 1; supplementary table of KD loss weights)."""

    reg: float = 1.0  # lambda_reg: box regression (+ direction) part of the detection loss; paper 1.0
    cls: float = 1.0  # lambda_cls: classification part of the detection loss; paper 1.0
    feat: float = 0.1  # lambda_feat: feature-KD; paper 0.1
    l_reg: float = 0.3  # lambda_l-reg: logit-KD box regression; paper 0.3
    l_cls: float = 0.001  # lambda_l-cls: logit-KD classification; paper 0.001

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if getattr(self, f.name) < 0:
                raise ValueError(f"key 'weights.{f.name}' must be >= 0, got {getattr(self, f.name)}")


@dataclass(frozen=True)
class KDConfig(ConfigFile):
    """What a distilled student adds to a training: the variant, its weights and thresholds, its schedule."""

    WHERE: ClassVar[str] = "kd config"
    FILE_KIND: ClassVar[str] = "KD config"

    variant: str = "joint"  # one of VARIANTS; `lerojd train --kd-variant` overrides it per run
    weights: KDWeights = field(default_factory=KDWeights)  # the lambdas of paper eq. 1
    tau: tuple[float, ...] = (0.6, 0.5, 0.5)  # label-KD: a teacher box is kept if its score > tau[class]
    label_duplicate_iou: float = 0.1  # label-KD: a teacher box whose rotated BEV IoU with a GT box exceeds
    # this describes that GT object and is dropped (objects do not overlap in BEV; our choice)
    logit_reg_anchors: str = "teacher_confident"  # logit-KD regression's anchors, one of LOGIT_REG_ANCHORS:
    # "teacher_confident" (see logit_score_thresh) or "student_positive" (the release: box_cls_labels > 0)
    logit_score_thresh: float = 0.5  # logit-KD regression with "teacher_confident": anchors whose teacher max
    # class probability is >= this (the teacher deems an object more likely than not there); the paper names none
    roi_grid: int = 7  # feature-KD: rotated RoI-align samples per box side (SparseKD: 7)
    teacher_bn_eval: bool = True  # teacher BatchNorm in eval mode (running statistics); the release: false
    epochs: int = 125  # the student's epoch limit (replaces the train config's max_epochs_first)
    lr: float = 0.003  # the student's peak one-cycle learning rate (replaces schedule.lr)

    def __post_init__(self):
        object.__setattr__(self, "tau", tuple(float(t) for t in self.tau))
        if self.variant not in VARIANTS:
            raise ValueError(f"key 'variant': {self.variant!r} is not one of {', '.join(VARIANTS)}")
        if self.logit_reg_anchors not in LOGIT_REG_ANCHORS:
            raise ValueError(f"key 'logit_reg_anchors': {self.logit_reg_anchors!r} is not one of "
                             f"{', '.join(LOGIT_REG_ANCHORS)}")
        if not self.tau or not all(0.0 <= t <= 1.0 for t in self.tau):
            raise ValueError(f"key 'tau': expected scores in [0, 1], one per class, got {list(self.tau)}")
        for name in ("label_duplicate_iou", "logit_score_thresh"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"key {name!r} must lie in [0, 1], got {getattr(self, name)}")
        if self.roi_grid < 1 or self.epochs < 1 or self.lr <= 0:
            raise ValueError("keys 'roi_grid' and 'epochs' must be >= 1 and 'lr' > 0")

    @property
    def terms(self) -> frozenset[str]:
        """The KD terms of the variant: a subset of {"logit", "feature", "label"}."""
        return VARIANT_TERMS[self.variant]

    @property
    def needs_teacher(self) -> bool:
        """Whether a training step runs the teacher (not for "init")."""
        return bool(self.terms)

    def with_variant(self, variant: str) -> KDConfig:
        try:
            return dataclasses.replace(self, variant=variant)
        except ValueError as err:
            raise ConfigError(f"kd config: {err}") from None



def load_kd_config(path: str | Path) -> KDConfig:
    """Read a KD config YAML (a mapping of KDConfig keys) into a validated KDConfig."""
    return KDConfig.load(path)


def student_train_config(train: TrainConfig, kd: KDConfig, stage: str = "first") -> TrainConfig:
    """The student's training config: `train` with the KD config's epoch limit and peak learning rate.

    A student is one first-stage training (initialised from its teacher), so `stage` must be "first".
    """
    if stage != STAGES[0]:
        raise ConfigError(f"a distilled student is a first-stage training; got stage {stage!r}")
    return dataclasses.replace(train, max_epochs_first=kd.epochs,
                               schedule=dataclasses.replace(train.schedule, lr=kd.lr))
