"""Cross-modal knowledge distillation: a frozen lidar / radar+lidar teacher trains a radar-only student.

    cfg = load_kd_config("config/kd/small.yaml").with_variant("feature")
    teacher = Teacher.from_checkpoint(teacher_weights, bn_eval=cfg.teacher_bn_eval, modality="RL")
    distiller = Distiller(cfg, student_model_config, teacher)   # holds the feature adapter, if any
    loss, parts = distiller.loss(student, collate_with_teacher(samples))

Variants (paper Sec. 3.1, Table 4): init, logit, feature, label, joint. The loss terms are pure functions
in `losses`; the rotated RoI align of feature-KD is `roi_align`.
"""

from lerojd import lazy_exports

_EXPORTS = {
    **dict.fromkeys(("VARIANTS", "KDConfig", "KDWeights", "load_kd_config", "student_train_config"),
                    "lerojd.kd.config"),
    **dict.fromkeys(("Distiller", "kd_losses"), "lerojd.kd.distill"),
    **dict.fromkeys(("KDSpec", "build_distiller", "teacher_assembler"), "lerojd.kd.engine"),
    **dict.fromkeys(("feature_loss", "logit_cls_loss", "logit_reg_loss", "merge_teacher_boxes"), "lerojd.kd.losses"),
    "rotated_roi_align": "lerojd.kd.roi_align",
    **dict.fromkeys(("FeatureAdapter", "Teacher", "collate_with_teacher"), "lerojd.kd.teacher"),
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)  # torch loads on first use (lerojd.kd.terms without)
__all__ = sorted(_EXPORTS)
