"""One distilled training step's objective: the student's detection loss plus the KD terms of its variant.

    L = lambda_cls L_cls + lambda_reg L_reg                      (on the GT set, or label-KD's merged set)
      + lambda_l-reg L_l-reg + lambda_l-cls L_l-cls              (logit-KD)
      + lambda_feat L_feat                                       (feature-KD)

(paper eq. 1). L_cls is the detector's focal classification loss and L_reg its box regression plus
direction loss (OpenPCDet's box loss), each with the detector's own loss weights; label-KD swaps the GT
set for `merge_teacher_boxes`. "init" is the plain detection loss (all lambdas of the detection loss 1 by
default) and runs no teacher.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from lerojd.errors import ConfigError
from lerojd.kd.config import KDConfig
from lerojd.kd.losses import (
    confident_anchors,
    feature_loss,
    logit_cls_loss,
    logit_reg_loss,
    merge_teacher_boxes,
    positive_anchors,
)
from lerojd.kd.teacher import FeatureAdapter, Teacher
from lerojd.kd.terms import offered_variants, unsupported_terms
from lerojd.models import Detector
from lerojd.models.parts.losses import anchor_targets
from lerojd.models.registry import DetectorConfig


def kd_losses(student_preds: dict[str, Tensor], teacher_preds: dict[str, Tensor], batch: dict[str, Any],
              cfg: KDConfig, adapter: nn.Module | None, model_cfg: DetectorConfig,
              student_labels: Tensor | None = None) -> dict[str, Tensor]:
    """The weighted logit- and feature-KD terms of `cfg.variant` (label-KD acts on the GT set instead).

    student_preds / teacher_preds: `Detector.forward` outputs; batch["gt_boxes"] (B, G, 8) radar frame;
    model_cfg: the student's (classes, smooth-L1 beta, code weights, point-cloud range); student_labels:
    the student's anchor target labels (B, N_anchors) on the detection loss's GT set
    (`lerojd.models.parts.losses.anchor_targets`), needed by logit-KD with `logit_reg_anchors: student_positive`.
    Returns {"l_reg", "l_cls"} for logit-KD and {"feat"} for feature-KD, each multiplied by its lambda.
    """
    w, out = cfg.weights, {}
    if "logit" in cfg.terms:
        code_weights = student_preds["box"].new_tensor(model_cfg.code_weights)
        anchors = logit_reg_anchors(cfg, teacher_preds["cls"], model_cfg.num_classes, student_labels)
        out["l_reg"] = w.l_reg * logit_reg_loss(student_preds["box"], teacher_preds["box"], anchors,
                                                beta=model_cfg.smooth_l1_beta, code_weights=code_weights)
        out["l_cls"] = w.l_cls * logit_cls_loss(student_preds["cls"], teacher_preds["cls"])
    if "feature" in cfg.terms:
        if adapter is None:
            raise ValueError("feature-KD needs the student's feature adapter")
        out["feat"] = w.feat * feature_loss(student_preds["bev_features"], teacher_preds["bev_features"],
                                            batch["gt_boxes"], adapter, model_cfg.point_cloud_range, cfg.roi_grid)
    return out


def logit_reg_anchors(cfg: KDConfig, teacher_cls: Tensor, num_classes: int,
                      student_labels: Tensor | None) -> Tensor:
    """Bool (B, N_anchors): the anchors logit-KD regresses on, by `cfg.logit_reg_anchors`."""
    if cfg.logit_reg_anchors == "teacher_confident":
        return confident_anchors(teacher_cls, num_classes, cfg.logit_score_thresh)
    if student_labels is None:
        raise ValueError("logit-KD with logit_reg_anchors 'student_positive' needs the student's anchor labels")
    return positive_anchors(student_labels)


def check_compatible(student: DetectorConfig, teacher: DetectorConfig, cfg: KDConfig) -> None:
    """ConfigError unless the teacher's model can distil into the student's for the variant's terms."""
    for role, model_cfg in (("student", student), ("teacher", teacher)):
        missing = unsupported_terms(model_cfg.DETECTOR, cfg.variant)
        if missing:
            raise ConfigError(f"KD variant {cfg.variant!r} needs the {' and '.join(missing)} term(s), which the "
                              f"{role}'s detector {model_cfg.DETECTOR!r} does not offer; it trains "
                              f"{offered_variants(model_cfg.DETECTOR)} (lerojd/kd/terms.py)")
    if len(cfg.tau) != student.num_classes:
        raise ConfigError(f"kd config key 'tau': {len(cfg.tau)} thresholds for {student.num_classes} classes")
    if cfg.terms and teacher.class_names != student.class_names:
        raise ConfigError(f"teacher classes {teacher.class_names} differ from the student's {student.class_names}")
    if "logit" in cfg.terms and (teacher.anchors != student.anchors
                                 or teacher.anchor_rotations != student.anchor_rotations
                                 or teacher.feature_map_size != student.feature_map_size
                                 or teacher.point_cloud_range != student.point_cloud_range):
        raise ConfigError("logit-KD needs the teacher's anchor grid (anchors, rotations, feature map, range) "
                          "to equal the student's")
    if "feature" in cfg.terms and teacher.point_cloud_range != student.point_cloud_range:
        raise ConfigError("feature-KD needs teacher and student BEV maps over the same point_cloud_range")


class Distiller(nn.Module):
    """The KD objective of one student: its config, frozen teacher and feature adapter.

    A module so that the adapter (its only parameters, present for the feature terms) can go into the
    optimiser and checkpoints with `parameters()` / `state_dict()`; the teacher is held outside the module
    tree, so it is neither trained nor saved.
    """

    def __init__(self, cfg: KDConfig, student_cfg: DetectorConfig, teacher: Teacher | None):
        super().__init__()
        if cfg.needs_teacher and teacher is None:
            raise ConfigError(f"KD variant {cfg.variant!r} needs a teacher")
        if teacher is not None:
            check_compatible(student_cfg, teacher.config, cfg)
        self.cfg, self.student_cfg = cfg, student_cfg
        self._teacher = [teacher]  # a list: keeps the teacher out of this module's parameters and state
        self.adapter = None
        if "feature" in cfg.terms:
            self.adapter = FeatureAdapter(sum(student_cfg.num_upsample_filters),
                                          sum(teacher.config.num_upsample_filters), student_cfg.bn_eps,
                                          student_cfg.bn_momentum)

    @property
    def teacher(self) -> Teacher | None:
        return self._teacher[0]

    def loss(self, model: Detector, batch: dict[str, Any]) -> tuple[Tensor, dict[str, float]]:
        """The student's step loss on a batch of `collate_with_teacher` -> (scalar, its parts as floats)."""
        preds = model(batch)
        if self.adapter is not None:
            self.adapter.train(model.training)  # the adapter's BN follows the student's mode
        w, gt = self.cfg.weights, batch["gt_boxes"]
        if not self.cfg.needs_teacher:
            total, parts = model.weighted_loss(preds, gt, w.cls, w.reg)
            return total, {k: float(v.detach()) for k, v in parts.items()}
        teacher_preds = self.teacher(batch)
        if "label" in self.cfg.terms:
            tau = torch.tensor(self.cfg.tau, dtype=gt.dtype)
            gt = merge_teacher_boxes(gt, self.teacher.detections(teacher_preds), tau, self.cfg.label_duplicate_iou)
        total, parts = model.weighted_loss(preds, gt, w.cls, w.reg)
        kd = kd_losses(preds, teacher_preds, batch, self.cfg, self.adapter, self.student_cfg,
                       student_labels=self._student_labels(model, gt))
        for value in kd.values():
            total = total + value
        return total, {k: float(v.detach()) for k, v in {**parts, **kd}.items()}

    def _student_labels(self, model: Detector, gt: Tensor) -> Tensor | None:
        """The student's anchor labels on the detection loss's GT set `gt` (label-KD's merged set under
        label-KD, as the release's `box_cls_labels`), when logit-KD regresses on its positive anchors. The
        detection loss assigns them too; repeating it here keeps the detectors' loss API as it is, at about 6 %
        of a small-scale CPU step (`benchmarks/kd_step.py` times it)."""
        if "logit" not in self.cfg.terms or self.cfg.logit_reg_anchors != "student_positive":
            return None
        return anchor_targets(model, gt)[0]
