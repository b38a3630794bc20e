"""The frozen teacher, the distillation objective and teacher / student frames: gradients reach the student
and the adapter only, the teacher never changes, and the teacher sees the student's augmented frame."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import torch

from lerojd.data import augment
from lerojd.data.dataset import AssemblyConfig, DetectionDataset, FrameAssembler
from lerojd.data.features import COLUMN
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout
from lerojd.errors import ConfigError, DataError
from lerojd.kd import Distiller, KDConfig, Teacher, collate_with_teacher, kd_losses, rotated_roi_align
from lerojd.kd.losses import gt_rois, logit_reg_loss, merge_teacher_boxes
from lerojd.kd.terms import VARIANTS, offered_variants
from lerojd.models import build_detector, load_model_config
from lerojd.models.parts.losses import anchor_targets
from lerojd.training import checkpoint
from tests.kd.test_losses import identity_adapter, random_batch, tiny_model_config
from tests.support.tiny_vod import write_tiny_vod

REPO = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.usefixtures("one_torch_thread")
RANGE = (0.0, -25.6, -3.0, 51.2, 25.6, 2.0)


@pytest.fixture(scope="module")
def student_net():
    torch.manual_seed(0)
    return build_detector(tiny_model_config())


@pytest.fixture(scope="module")
def teacher_net():
    torch.manual_seed(1)
    net = build_detector(tiny_model_config())
    with torch.no_grad():  # a confident teacher: many anchors above the logit-KD and label-KD thresholds
        net.head.conv_cls.bias.normal_(0.0, 3.0)
    return net


def state_copy(net) -> dict:
    return {k: v.detach().clone() for k, v in net.state_dict().items()}


def assert_same_state(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k


# ------------------------------------------------------------------------------------------------ gradients


@pytest.mark.parametrize("bn_eval", [True, False])
def test_gradients_reach_the_student_and_adapter_never_the_teacher(student_net, teacher_net, bn_eval):
    student = copy.deepcopy(student_net).train()
    teacher = Teacher(copy.deepcopy(teacher_net), bn_eval=bn_eval)
    before = state_copy(teacher.model)
    cfg = KDConfig(variant="joint", logit_score_thresh=0.2, tau=(0.3, 0.3, 0.3))
    distiller = Distiller(cfg, student.cfg, teacher)
    batch = random_batch(0, teacher=True)
    loss, parts = distiller.loss(student, batch)
    assert set(parts) == {"cls", "loc", "dir", "l_reg", "l_cls", "feat"} and all(v > 0 for v in parts.values())
    loss.backward()
    assert all(p.grad is not None for p in student.parameters())
    assert student.head.conv_box.weight.grad.abs().sum() > 0 and student.vfe.linear.weight.grad.abs().sum() > 0
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in distiller.adapter.parameters())
    assert all(not p.requires_grad and p.grad is None for p in teacher.model.parameters())
    assert_same_state(before, state_copy(teacher.model))  # BN running statistics included
    # the adapter is the objective's only state; the teacher is neither in it nor in its parameters
    assert set(distiller.state_dict()) == {f"adapter.{k}" for k in distiller.adapter.state_dict()}
    assert sum(p.numel() for p in distiller.parameters()) == sum(p.numel() for p in distiller.adapter.parameters())


@pytest.mark.parametrize("variant, term", [("logit", "l_reg"), ("logit", "l_cls"), ("feature", "feat")])
def test_each_term_alone_reaches_the_student(student_net, teacher_net, variant, term):
    student = copy.deepcopy(student_net).train()
    distiller = Distiller(KDConfig(variant=variant, logit_score_thresh=0.2), student.cfg,
                          Teacher(copy.deepcopy(teacher_net)))
    batch = random_batch(1, teacher=True)
    preds = student(batch)
    terms = kd_losses(preds, distiller.teacher(batch), batch, distiller.cfg, distiller.adapter, student.cfg)
    terms[term].backward()
    assert student.backbone.blocks[0][0].weight.grad.abs().sum() > 0


def test_teacher_in_train_bn_mode_uses_batch_statistics_but_never_updates(teacher_net):
    batch = random_batch(2, teacher=True)
    frozen = Teacher(copy.deepcopy(teacher_net), bn_eval=False)
    before = state_copy(frozen.model)
    out = frozen(batch)
    reference = copy.deepcopy(teacher_net).train()  # the same network, normalising with batch statistics
    reference.pillarizer.eval()  # ... and the teacher's (eval) pillar limit
    with torch.no_grad():
        expected = reference({"points": batch["teacher_points"], "frames": batch["frames"]})
    torch.testing.assert_close(out["cls"], expected["cls"])
    assert_same_state(before, state_copy(frozen.model))
    eval_out = Teacher(copy.deepcopy(teacher_net))(batch)
    assert not torch.allclose(eval_out["cls"], out["cls"])


# ----------------------------------------------------------------------------------- the objective, set-up


def test_init_runs_no_teacher_and_is_the_detection_loss(student_net):
    student = copy.deepcopy(student_net).train()
    batch = random_batch(3)  # no teacher cloud at all
    loss, parts = Distiller(KDConfig(variant="init"), student.cfg, None).loss(student, batch)
    expected, expected_parts = student.loss(student(batch), batch)
    assert float(loss.detach()) == pytest.approx(float(expected.detach()), rel=1e-6)
    assert set(parts) == {"cls", "loc", "dir"}


def test_label_kd_without_confident_teacher_boxes_is_the_gt_loss(student_net, teacher_net):
    student = copy.deepcopy(student_net).train()
    batch = random_batch(4, teacher=True)
    teacher = Teacher(copy.deepcopy(teacher_net))
    none_kept = Distiller(KDConfig(variant="label", tau=(1.0, 1.0, 1.0)), student.cfg, teacher)
    loss, _ = none_kept.loss(student, batch)
    plain, _ = student.loss(student(batch), batch)
    assert float(loss.detach()) == pytest.approx(float(plain.detach()), rel=1e-6)
    some_kept = Distiller(KDConfig(variant="label", tau=(0.2, 0.2, 0.2)), student.cfg, teacher)
    assert float(some_kept.loss(student, batch)[0].detach()) != pytest.approx(float(plain.detach()), rel=1e-3)


def test_logit_kd_on_student_positives_uses_the_merged_set_of_label_kd(student_net, teacher_net):
    # as the release's box_cls_labels: the student's assignment on the set its detection loss sees
    student = copy.deepcopy(student_net).train()
    teacher = Teacher(copy.deepcopy(teacher_net))
    cfg = KDConfig(variant="joint", logit_reg_anchors="student_positive", tau=(0.3, 0.3, 0.3))
    batch = random_batch(7, teacher=True)
    torch.manual_seed(0)
    _, parts = Distiller(cfg, student.cfg, teacher).loss(student, batch)
    torch.manual_seed(0)
    preds, t_preds = student(batch), teacher(batch)
    merged = merge_teacher_boxes(batch["gt_boxes"], teacher.detections(t_preds), torch.tensor(cfg.tau), 0.1)
    assert merged.shape[1] > batch["gt_boxes"].shape[1]  # the teacher adds boxes
    labels, _ = anchor_targets(student, merged)
    expected = 0.3 * logit_reg_loss(preds["box"], t_preds["box"], labels > 0, beta=student.cfg.smooth_l1_beta,
                                    code_weights=student.code_weights)
    assert parts["l_reg"] == pytest.approx(float(expected.detach()), rel=1e-6)
    gt_labels, _ = anchor_targets(student, batch["gt_boxes"])
    assert not torch.equal(labels > 0, gt_labels > 0)


def test_setup_errors(student_net, teacher_net):
    cfg = tiny_model_config()
    with pytest.raises(ConfigError, match="needs a teacher"):
        Distiller(KDConfig(variant="feature"), cfg, None)
    teacher = Teacher(copy.deepcopy(teacher_net))
    with pytest.raises(ConfigError, match="'tau'"):
        Distiller(KDConfig(variant="label", tau=(0.5, 0.5)), cfg, teacher)
    coarse = Teacher(build_detector(tiny_model_config(pillar_size=[1.6, 1.6, 5.0])))
    with pytest.raises(ConfigError, match="anchor grid"):
        Distiller(KDConfig(variant="logit"), cfg, coarse)
    with pytest.raises(ConfigError, match="teacher cloud"):
        collate_with_teacher([{"frame": "00000", "points": np.zeros((0, 9), np.float32),
                               "gt_boxes": np.zeros((0, 7), np.float32), "gt_labels": np.zeros(0, np.int64)}])


def test_a_variant_the_detector_does_not_offer_is_refused(teacher_net):
    dsvt = load_model_config(REPO / "config/models/dsvt_p.yaml", "small")
    teacher = Teacher(copy.deepcopy(teacher_net))
    for variant, missing in (("logit", "logit"), ("label", "label"), ("joint", "label and logit")):
        with pytest.raises(ConfigError, match=f"KD variant '{variant}' needs the {missing} term\\(s\\), which the "
                                              "student's detector 'dsvt_p' does not offer; it trains "
                                              r"\['init', 'feature'\]"):
            Distiller(KDConfig(variant=variant), dsvt, teacher)
    assert offered_variants("pointpillars") == list(VARIANTS) == offered_variants("voxel_rcnn")


def test_feature_kd_across_widths_and_map_sizes(student_net):
    # a wider teacher on a coarser map: the adapter maps 24 -> 48 channels, the student map is resized
    torch.manual_seed(2)
    wide = build_detector(tiny_model_config(num_upsample_filters=[16, 16, 16], pillar_size=[1.6, 1.6, 5.0]))
    student = copy.deepcopy(student_net).train()
    distiller = Distiller(KDConfig(variant="feature"), student.cfg, Teacher(wide))
    assert distiller.adapter[0].in_channels == 24 and distiller.adapter[0].out_channels == 48
    loss, parts = distiller.loss(student, random_batch(5, teacher=True))
    loss.backward()
    assert parts["feat"] > 0 and distiller.adapter[0].weight.grad.abs().sum() > 0


def test_teacher_from_checkpoint(tmp_path, teacher_net):
    path = tmp_path / "teacher.pt"
    checkpoint.save(path, {"model": teacher_net.state_dict(), "model_config": teacher_net.cfg.to_dict(),
                           "run": {"modality": "RL"}})
    teacher = Teacher.from_checkpoint(path, modality="RL")
    assert all(not p.requires_grad for p in teacher.model.parameters()) and not teacher.model.training
    batch = random_batch(6, teacher=True)
    with torch.no_grad():
        expected = copy.deepcopy(teacher_net).eval()({"points": batch["teacher_points"], "frames": batch["frames"]})
    torch.testing.assert_close(teacher(batch)["box"], expected["box"])
    with pytest.raises(ConfigError, match="trained on RL, not on --teacher-modality L"):
        Teacher.from_checkpoint(path, modality="L")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(DataError, match="junk.pt"):
        Teacher.from_checkpoint(tmp_path / "junk.pt")


# -------------------------------------------------------------------- the teacher sees the student's frame


@pytest.fixture(scope="module")
def vod(tmp_path_factory):
    return write_tiny_vod(tmp_path_factory.mktemp("kd_vod"), n_frames=3, split=(1, 1, 1))


def _assembler(vod, modality):
    base = IndexSet.load(vod["base"]) if "L" in modality else None
    return FrameAssembler(VodLayout(vod["root"]), modality, base=base, config=AssemblyConfig(fov_only=False))


FLIP = augment.AugmentConfig(flip_prob=1.0, scale_min=1.03, scale_max=1.03, shuffle_points=True)


def test_radar_rows_of_the_teacher_cloud_are_the_students_points(vod):
    ds = DetectionDataset(_assembler(vod, "R"), vod["frames"], augment_config=FLIP, point_range=RANGE,
                          training=True, teacher=_assembler(vod, "RL"))
    s = ds[(0, 1)]
    assert s["aug"] == {"flip": True, "scale": pytest.approx(1.03)}
    radar = s["teacher_points"][s["teacher_points"][:, COLUMN["is_radar"]] == 1]
    order = lambda p: p[np.lexsort(p[:, :3].T)]  # noqa: E731  (the two clouds are shuffled independently)
    np.testing.assert_array_equal(order(radar), order(s["points"]))


def test_flipped_frame_teacher_and_student_features_line_up(vod):
    # the same network as teacher and student, the same sensor: on a flipped, scaled frame the two BEV maps
    # agree, and so do their RoI features on the (flipped) GT boxes; the release's un-augmented teacher cloud
    # gives other maps (its objects sit mirrored about y = 0)
    torch.manual_seed(3)
    net = build_detector(tiny_model_config(max_points_per_pillar=32)).eval()
    ds = DetectionDataset(_assembler(vod, "R"), vod["frames"], augment_config=FLIP, point_range=RANGE,
                          training=True, teacher=_assembler(vod, "R"))
    samples = [ds[(0, i)] for i in range(len(ds))]
    batch = collate_with_teacher(samples)
    teacher = Teacher(net)
    with torch.no_grad():
        student_bev = net(batch)["bev_features"]
        teacher_bev = teacher(batch)["bev_features"]
        release = dict(batch, teacher_points=collate_with_teacher(
            [dict(s, teacher_points=ds.raw(i)["teacher_points"]) for i, s in enumerate(samples)])["teacher_points"])
        release_bev = teacher(release)["bev_features"]
    torch.testing.assert_close(student_bev, teacher_bev, rtol=1e-5, atol=1e-5)
    boxes, b_idx = gt_rois(batch["gt_boxes"])
    assert len(boxes) >= 3
    rois = [rotated_roi_align(f, boxes, b_idx, RANGE) for f in (student_bev, teacher_bev, release_bev)]
    torch.testing.assert_close(rois[0], rois[1], rtol=1e-5, atol=1e-5)
    assert (rois[0] - rois[2]).abs().mean() > 0.1 * rois[0].abs().mean()
    # and the feature-KD term sees it: 0 when aligned, clearly positive for the release's teacher input
    distiller = Distiller(KDConfig(variant="feature"), net.cfg, teacher)
    distiller.adapter = identity_adapter(24)
    aligned = distiller.loss(net, batch)[1]["feat"]
    misaligned = distiller.loss(net, release)[1]["feat"]
    assert aligned < 1e-9 < misaligned
