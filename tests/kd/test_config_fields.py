"""Every field of the KD config takes effect: changed from a base to another valid value, it survives the
loader and a checkpoint's copy (to_dict / from_dict), moves the run's config digest, and changes what the
student's objective computes (its loss and parts on one fixed batch), or, for the fields the engine reads
elsewhere, what that path builds (the student's schedule, the teacher that `build_distiller` loads). A new
field without an entry here fails `test_every_kd_field_has_a_case`."""

from __future__ import annotations

import copy
import dataclasses

import pytest
import torch

from lerojd.config import digest
from lerojd.kd import Distiller, KDConfig, Teacher, student_train_config
from lerojd.kd.engine import KDSpec, build_distiller
from lerojd.kd.losses import merge_teacher_boxes
from lerojd.models import build_detector
from lerojd.training import checkpoint
from lerojd.training.config import TrainConfig
from tests.kd.test_losses import random_batch, tiny_model_config
from tests.support.field_changes import changed
from tests.test_config_fields import fields_of, get

pytestmark = pytest.mark.usefixtures("one_torch_thread")

# A base where every term is on and every threshold decides something: the joint variant, a teacher whose
# confident anchors pass low score thresholds, and label-KD boxes that overlap the ground truth.
BASE = KDConfig(variant="joint", tau=(0.3, 0.3, 0.3), logit_score_thresh=0.2, label_duplicate_iou=0.1)

# field -> another valid value; how its effect is seen: "loss" (the objective), "schedule"
# (student_train_config), "teacher" (the teacher build_distiller loads)
ALTERNATIVES = {
    "variant": ("feature", "loss"),
    "weights.reg": (2.0, "loss"),
    "weights.cls": (2.0, "loss"),
    "weights.feat": (0.5, "loss"),
    "weights.l_reg": (0.9, "loss"),
    "weights.l_cls": (0.01, "loss"),
    "tau": ((0.9, 0.3, 0.3), "loss"),  # and each class alone: test_each_class_has_its_own_tau
    "label_duplicate_iou": (0.9, "loss"),
    "logit_reg_anchors": ("student_positive", "loss"),
    "logit_score_thresh": (0.9, "loss"),
    "roi_grid": (3, "loss"),
    "teacher_bn_eval": (False, "teacher"),
    "epochs": (7, "schedule"),
    "lr": (0.01, "schedule"),
}


@pytest.fixture(scope="module")
def nets():
    torch.manual_seed(0)
    student = build_detector(tiny_model_config())
    torch.manual_seed(1)
    teacher = build_detector(tiny_model_config())
    # A teacher that detects every class with a score of about 0.83: channel a * C + c scores class c at
    # anchor a, whose class is a // rotations (the head's layout); its own class high, the others low.
    head, classes = teacher.head.conv_cls, teacher.cfg.num_classes
    rotations = head.bias.numel() // classes // classes
    with torch.no_grad():
        for ch in range(head.bias.numel()):
            anchor, cls = divmod(ch, classes)
            head.bias[ch] = 1.5 if cls == anchor // rotations else -4.0
    return student, teacher


def objective(cfg: KDConfig, nets) -> tuple:
    """The loss and its parts of a seeded student under `cfg` on one fixed batch with a teacher cloud."""
    student, teacher = nets
    torch.manual_seed(0)
    distiller = Distiller(cfg, student.cfg, Teacher(copy.deepcopy(teacher), bn_eval=cfg.teacher_bn_eval))
    loss, parts = distiller.loss(copy.deepcopy(student).train(), random_batch(0, teacher=True))
    return round(float(loss.detach()), 6), tuple(sorted((k, round(float(v), 6)) for k, v in parts.items()))


def test_every_kd_field_has_a_case():
    assert sorted(ALTERNATIVES) == sorted(fields_of(KDConfig))


@pytest.mark.parametrize("name", sorted(ALTERNATIVES))
def test_a_kd_field_is_kept_and_takes_effect(name, nets, tmp_path):
    value, seen = ALTERNATIVES[name]
    other = changed(BASE, name, value)
    assert get(other, name) == value and get(BASE, name) != value, f"{name}: the loader lost it"
    assert KDConfig.from_dict(other.to_dict()) == other, f"{name}: a checkpoint's copy loses it"
    assert digest(other.to_dict()) != digest(BASE.to_dict())
    if seen == "loss":
        assert objective(other, nets) != objective(BASE, nets), f"{name}: the objective ignores it"
    elif seen == "schedule":
        train = TrainConfig()
        before, after = student_train_config(train, BASE), student_train_config(train, other)
        assert (before.max_epochs_first, before.schedule.lr) != (after.max_epochs_first, after.schedule.lr)
        assert (after.max_epochs_first, after.schedule.lr) == (other.epochs, other.lr)
    else:  # the teacher build_distiller loads from a checkpoint keeps the mode
        student, teacher = nets
        path = tmp_path / "teacher.pt"
        checkpoint.save(path, {"model": teacher.state_dict(), "model_config": teacher.cfg.to_dict(),
                               "run": {"modality": "RL"}})
        modes = {}
        for cfg in (BASE, other):
            distiller = build_distiller(KDSpec(cfg, path, "RL"), student.cfg, "cpu")
            norms = [m for m in distiller.teacher.model.modules()
                     if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
            modes[cfg.teacher_bn_eval] = {m.training for m in norms}
        assert modes == {True: {False}, False: {True}}
        assert objective(other, nets) != objective(BASE, nets)


@pytest.mark.parametrize("cls", range(3))
def test_each_class_has_its_own_tau(cls, nets):
    # The teacher scores every class near 0.83: raising class `cls`'s tau above it leaves that class (ids
    # 1-based in the box rows, 0-based in the detections) with its ground truth only, the others with more.
    _, teacher = nets
    batch = random_batch(0, teacher=True)
    frozen = Teacher(copy.deepcopy(teacher))
    detections = frozen.detections(frozen(batch))
    tau = torch.tensor([0.9 if c == cls else 0.3 for c in range(3)])
    merged = merge_teacher_boxes(batch["gt_boxes"], detections, tau, duplicate_iou=1.0)
    for c in range(3):
        gt_count = int((batch["gt_boxes"][..., 7] == c + 1).sum())
        merged_count = int((merged[..., 7] == c + 1).sum())
        assert merged_count == gt_count if c == cls else merged_count > gt_count, (cls, c)
    label_only = dataclasses.replace(BASE, variant="label")
    assert objective(dataclasses.replace(label_only, tau=tuple(tau.tolist())), nets) != objective(label_only, nets)


def test_the_objective_of_one_config_is_reproducible(nets):
    assert objective(BASE, nets) == objective(dataclasses.replace(BASE), nets)
