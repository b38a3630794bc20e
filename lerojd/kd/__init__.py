"""Cross-modal knowledge distillation: a frozen lidar / radar+lidar teacher trains a radar-only student.

    cfg = load_kd_config("config/kd/small.yaml").with_variant("feature")
    teacher = Teacher.from_checkpoint(teacher_weights, bn_eval=cfg.teacher_bn_eval, modality="RL")
    distiller = Distiller(cfg, student_model_config, teacher)   # holds the feature adapter, if any
    loss, parts = distiller.loss(student, collate_with_teacher(samples))

Variants (paper Sec. 3.1, Table 4): init, logit, feature, label, joint. The loss terms are pure functions
in `losses`; the rotated RoI align of feature-KD is `roi_align`.
"""

from lerojd.kd.config import VARIANTS, KDConfig, KDWeights, load_kd_config, student_train_config
from lerojd.kd.distill import Distiller, kd_losses
from lerojd.kd.engine import KDSpec, build_distiller, teacher_assembler
from lerojd.kd.losses import (
    feature_loss,
    logit_cls_loss,
    logit_reg_loss,
    merge_teacher_boxes,
)
from lerojd.kd.roi_align import rotated_roi_align
from lerojd.kd.teacher import FeatureAdapter, Teacher, collate_with_teacher

__all__ = [
    "VARIANTS", "Distiller", "FeatureAdapter", "KDConfig", "KDSpec", "KDWeights", "Teacher", "build_distiller",
    "collate_with_teacher", "feature_loss", "kd_losses", "load_kd_config", "logit_cls_loss", "logit_reg_loss",
    "merge_teacher_boxes", "rotated_roi_align", "student_train_config", "teacher_assembler",
]
