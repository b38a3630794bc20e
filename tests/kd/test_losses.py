"""KD loss terms, label-KD's merged GT set and the KD config: hand cases and properties on a tiny detector."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F
import yaml

from lerojd.data.features import COLUMN
from lerojd.errors import ConfigError
from lerojd.kd import (
    FeatureAdapter,
    KDConfig,
    feature_loss,
    kd_losses,
    load_kd_config,
    logit_cls_loss,
    logit_reg_loss,
    merge_teacher_boxes,
    student_train_config,
)
from lerojd.kd.losses import confident_anchors, positive_anchors
from lerojd.models import build_detector, collate
from lerojd.models.parts.losses import add_sin_difference, detection_loss, flat_anchor_maps, smooth_l1
from lerojd.models.parts.targets import assign_targets
from lerojd.models.pointpillars.config import ModelConfig
from lerojd.training.config import TrainConfig

REPO = Path(__file__).resolve().parents[2]
TINY_MODEL = {  # over the `small` scale: 0.8 m pillars (64 x 64 grid, 32 x 32 head map), a narrow backbone
    "pillar_size": [0.8, 0.8, 5.0], "max_points_per_pillar": 8, "max_pillars_train": 2000,
    "max_pillars_eval": 2000, "layer_nums": [1, 1, 1], "num_filters": [8, 16, 16],
    "num_upsample_filters": [8, 8, 8],
}
BOXES = np.array([[10, 2, -0.2, 3.9, 1.6, 1.5, 0.3], [20, -3, 0.0, 0.8, 0.6, 1.7, 2.0],
                  [30, 6, 0.0, 1.8, 0.6, 1.7, -1.0]], np.float32)
LABELS = np.array([0, 1, 2])

pytestmark = pytest.mark.usefixtures("one_torch_thread")


def tiny_model_config(**overrides) -> ModelConfig:
    doc = yaml.safe_load((REPO / "config/models/pointpillars.yaml").read_text())
    return ModelConfig.from_dict({**doc["base"], **doc["scales"]["small"], **TINY_MODEL, **overrides})


def random_batch(seed: int, n_points: int = 400, batch_size: int = 2, teacher: bool = False) -> dict:
    """Random radar + lidar points around three boxes per frame; with `teacher`, an own teacher cloud."""
    rng = np.random.default_rng(seed)

    def cloud():
        pts = np.zeros((n_points, 9), np.float32)
        pts[:, :3] = np.column_stack([rng.uniform(0, 51.2, n_points), rng.uniform(-25.6, 25.6, n_points),
                                      rng.uniform(-1, 1, n_points)])
        near = rng.integers(0, len(BOXES), n_points // 2)  # half the points on the objects
        pts[: n_points // 2, :2] = BOXES[near, :2] + rng.normal(0, 0.7, (n_points // 2, 2))
        radar = rng.random(n_points) < 0.3
        pts[radar, COLUMN["rcs"]] = rng.normal(-5, 10, radar.sum())
        pts[radar, COLUMN["v_r_comp"]] = rng.normal(0, 3, radar.sum())
        pts[radar, COLUMN["is_radar"]] = 1.0
        pts[~radar, COLUMN["intensity"]] = rng.random((~radar).sum())
        return pts

    samples = [{"points": cloud(), "gt_boxes": BOXES[: 3 - i], "gt_labels": LABELS[: 3 - i], "frame": f"{i:05d}"}
               for i in range(batch_size)]
    batch = collate(samples)
    if teacher:
        batch["teacher_points"] = collate([{**s, "points": cloud()} for s in samples])["points"]
    return batch


def identity_adapter(channels: int, eps: float = 1e-3) -> FeatureAdapter:
    """An adapter that, in eval mode, maps a non-negative map onto itself (up to rounding)."""
    adapter = FeatureAdapter(channels, channels, bn_eps=eps)
    with torch.no_grad():
        adapter[0].weight.copy_(torch.eye(channels).view(channels, channels, 1, 1))
        adapter[1].running_var.fill_(1.0 - eps)
    return adapter.eval()


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    net = build_detector(tiny_model_config())
    with torch.no_grad():  # a less uniform head than the initial one, so that some anchors look confident
        net.head.conv_cls.bias.normal_(0.0, 2.0)
        net.head.conv_box.weight.normal_(0.0, 0.05)
    return net


# ------------------------------------------------------------------------------------- logit-KD, by hand


def test_logit_reg_by_hand_code_weights_before_smooth_l1():
    # one location, A = 1 anchor, K = 1 class: the teacher is confident (sigmoid(2) > 0.5)
    s = torch.tensor([0.1, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0]).view(1, 1, 1, 7)
    t = torch.tensor([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).view(1, 1, 1, 7)
    cw = torch.tensor([1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0])
    confident = confident_anchors(torch.full((1, 1, 1, 1), 2.0), num_classes=1, score_thresh=0.5)
    got = logit_reg_loss(s, t, confident, beta=1 / 9, code_weights=cw)
    # |0.1| < 1/9: 0.5 * 0.01 * 9 = 0.045; z: 2 * 0.5 = 1.0 >= 1/9: 1.0 - 0.5 / 9
    assert math.isclose(float(got), 0.045 + 1.0 - 0.5 / 9, rel_tol=1e-6)
    # below the threshold the anchor does not count
    unsure = confident_anchors(torch.full((1, 1, 1, 1), -2.0), num_classes=1, score_thresh=0.5)
    assert not unsure.any() and float(logit_reg_loss(s, t, unsure, beta=1 / 9, code_weights=cw)) == 0.0


def test_logit_reg_ignores_a_half_turn_and_normalises_per_sample():
    b, a = 2, 3
    t = torch.randn(b, 2, 2, a * 7)
    s = t.clone()
    s[..., 6::7] += math.pi  # sin-difference: headings a half-turn apart agree (the direction head decides)
    every = torch.ones((b, 2 * 2 * a), dtype=torch.bool)
    kw = {"beta": 1 / 9, "code_weights": torch.ones(7)}
    assert float(logit_reg_loss(s, t, every, **kw)) < 1e-5
    s2 = t + 1.0
    ps, pt = add_sin_difference(s2.reshape(b, -1, 7), t.reshape(b, -1, 7))
    per_anchor = smooth_l1(ps - pt, 1 / 9).sum(-1)  # (B, 12)
    np.testing.assert_allclose(float(logit_reg_loss(s2, t, every, **kw)), float(per_anchor.mean(-1).mean()),
                               rtol=1e-6)  # every anchor chosen: the mean per sample, then over the batch
    some = torch.zeros_like(every)
    some[0, [1, 5]] = True  # sample 0: two anchors, each 1/2; sample 1: none (normaliser clamped to 1)
    expected = (per_anchor[0, 1] + per_anchor[0, 5]) / 2 / b
    np.testing.assert_allclose(float(logit_reg_loss(s2, t, some, **kw)), float(expected), rtol=1e-6)


def test_logit_reg_needs_the_same_anchor_grid_and_a_mask_of_its_anchors():
    with pytest.raises(ValueError, match="same anchor grid"):
        logit_reg_loss(torch.zeros(1, 2, 2, 7), torch.zeros(1, 4, 4, 7), torch.ones((1, 16), dtype=torch.bool),
                       beta=1 / 9, code_weights=torch.ones(7))
    with pytest.raises(ValueError, match="anchor mask"):
        logit_reg_loss(torch.zeros(1, 2, 2, 14), torch.zeros(1, 2, 2, 14), torch.ones((1, 4), dtype=torch.bool),
                       beta=1 / 9, code_weights=torch.ones(7))


def test_positive_anchors_are_the_foreground_labels_only():
    labels = torch.tensor([[-1, 0, 1, 3], [2, -1, 0, 0]])  # ignored, background, classes 1..K
    assert positive_anchors(labels).tolist() == [[False, False, True, True], [True, False, False, False]]


def test_logit_cls_by_hand_sums_the_channels_of_a_location():
    # one location, A = 2 anchors x K = 3 classes; the student's probabilities 0.5, the teacher's below
    p_t = torch.tensor([0.75, 0.5, 0.25, 0.9, 0.5, 0.6])
    s, t = torch.zeros(1, 1, 1, 6), torch.logit(p_t).view(1, 1, 1, 6)
    by_hand = 0.25 ** 2 + 0 + 0.25 ** 2 + 0.4 ** 2 + 0 + 0.1 ** 2  # = 0.3; the old mean over elements: 0.05
    assert math.isclose(float(logit_cls_loss(s, t)), by_hand, rel_tol=1e-6)
    # two frames of 2 x 2 locations: the mean over the 8 locations of each location's channel sum
    s = torch.zeros(2, 2, 2, 6)
    t = torch.zeros(2, 2, 2, 6)
    t[0, 1, 0] = torch.logit(p_t)  # one location as above, the other seven agree with the student
    assert math.isclose(float(logit_cls_loss(s, t)), by_hand / 8, rel_tol=1e-6)


def test_logit_cls_per_location_scale_does_not_change_with_the_anchors_per_location():
    # the same location with A = 1 (K = 3) and with A = 3: the added anchors agree (difference 0) ...
    p_t = torch.tensor([0.75, 0.5, 0.25])
    one_anchor = logit_cls_loss(torch.zeros(1, 1, 1, 3), torch.logit(p_t).view(1, 1, 1, 3))
    three = torch.zeros(1, 1, 1, 9)
    three[..., :3] = torch.logit(p_t)
    # ... so the location's term stays 2 * 0.25^2 (a mean over every element would divide it by 3 more)
    assert math.isclose(float(one_anchor), 0.125, rel_tol=1e-6)
    assert math.isclose(float(logit_cls_loss(torch.zeros(1, 1, 1, 9), three)), 0.125, rel_tol=1e-6)


def test_logit_cls_resizes_the_student():
    t = torch.full((1, 2, 2, 3), math.log(3.0))  # probabilities 0.75 against the student's 0.5
    # a student map of another size is resized (bilinearly) to the teacher's: a constant stays constant
    assert math.isclose(float(logit_cls_loss(torch.zeros(1, 4, 4, 3), t)), 3 * 0.25 ** 2, rel_tol=1e-6)
    s_big = torch.randn(2, 8, 8, 3)
    t_small = torch.randn(2, 4, 4, 3)
    resized = F.interpolate(torch.sigmoid(s_big).permute(0, 3, 1, 2), size=(4, 4), mode="bilinear",
                            align_corners=False).permute(0, 2, 3, 1)
    squared = (resized - torch.sigmoid(t_small)) ** 2  # (2, 4, 4, 3): 32 locations on the teacher's grid
    np.testing.assert_allclose(float(logit_cls_loss(s_big, t_small)), float(squared.sum() / 32), rtol=1e-6)
    with pytest.raises(ValueError, match="anchors x classes"):
        logit_cls_loss(torch.zeros(1, 2, 2, 3), torch.zeros(1, 2, 2, 6))


# --------------------------------------------- every KD term: 0 for the same network and input, else > 0


def _all_terms(student, teacher, batch, adapter, thresh=0.0):
    cfg = KDConfig(variant="joint", logit_score_thresh=thresh)
    with torch.no_grad():
        s_preds, t_preds = student(batch), teacher(batch)
        return kd_losses(s_preds, t_preds, batch, cfg, adapter, student.cfg), t_preds


def test_terms_vanish_for_the_same_network_on_the_same_input(model):
    student = copy.deepcopy(model).eval()
    teacher = copy.deepcopy(model).eval()
    batch = random_batch(0)
    terms, t_preds = _all_terms(student, teacher, batch, identity_adapter(24), thresh=0.3)
    # the regression term is not vacuous: the teacher is confident about some anchors
    assert int(confident_anchors(t_preds["cls"], 3, 0.3).sum()) > 0
    assert set(terms) == {"l_reg", "l_cls", "feat"}
    for name, value in terms.items():
        assert abs(float(value)) < 1e-9, name


def test_terms_are_positive_for_another_network_or_another_input(model):
    teacher = copy.deepcopy(model).eval()
    other = copy.deepcopy(model).eval()
    with torch.no_grad():
        for p in other.parameters():
            p.add_(0.05 * torch.randn_like(p))
    batch = random_batch(0)
    terms, _ = _all_terms(other, teacher, batch, identity_adapter(24))
    assert all(float(v) > 0 for v in terms.values()), terms
    # the same network on another cloud (a teacher seeing lidar, say): positive too
    student = copy.deepcopy(model).eval()
    moved = random_batch(1)
    with torch.no_grad():
        s_preds, t_preds = student(moved), teacher(batch)
        terms = kd_losses(s_preds, t_preds, batch, KDConfig(variant="joint", logit_score_thresh=0.0),
                          identity_adapter(24), student.cfg)
    assert all(float(v) > 0 for v in terms.values()), terms


def test_variants_pick_their_terms_and_weights(model):
    net = copy.deepcopy(model).eval()
    batch = random_batch(0)
    with torch.no_grad():
        preds = net(batch)
        moved = net(random_batch(3))
    adapter = identity_adapter(24).requires_grad_(False)
    unit = KDConfig.from_dict({"variant": "joint", "weights": {"l_reg": 1.0, "l_cls": 1.0, "feat": 1.0}})
    raw = kd_losses(moved, preds, batch, unit, adapter, net.cfg)
    paper = kd_losses(moved, preds, batch, KDConfig(variant="joint"), adapter, net.cfg)
    for name, lam in (("l_reg", 0.3), ("l_cls", 0.001), ("feat", 0.1)):
        np.testing.assert_allclose(float(paper[name]), lam * float(raw[name]), rtol=1e-6)
    assert set(kd_losses(moved, preds, batch, KDConfig(variant="logit"), None, net.cfg)) == {"l_reg", "l_cls"}
    assert set(kd_losses(moved, preds, batch, KDConfig(variant="feature"), adapter, net.cfg)) == {"feat"}
    assert kd_losses(moved, preds, batch, KDConfig(variant="label"), None, net.cfg) == {}
    assert kd_losses(moved, preds, batch, KDConfig(variant="init"), None, net.cfg) == {}


def test_logit_reg_on_the_students_positive_anchors(model):
    net = copy.deepcopy(model).eval()
    batch = random_batch(0)
    with torch.no_grad():
        teacher, student = net(batch), net(random_batch(3))
    labels, _ = assign_targets(net.anchors, net.anchor_grid, net.anchor_classes, batch["gt_boxes"], net.matched,
                               net.unmatched)
    cfg = KDConfig(variant="logit", logit_reg_anchors="student_positive")
    got = kd_losses(student, teacher, batch, cfg, None, net.cfg, student_labels=labels)["l_reg"]
    # by hand: per frame the mean over its positive anchors of the smooth-L1 sum, then the mean over frames
    ps, pt = add_sin_difference(student["box"].reshape(2, -1, 7), teacher["box"].reshape(2, -1, 7))
    per_anchor = smooth_l1(ps - pt, net.cfg.smooth_l1_beta).sum(-1)
    expected = sum(per_anchor[i][labels[i] > 0].mean() for i in range(2)) / 2
    assert int((labels > 0).sum()) > 0
    np.testing.assert_allclose(float(got), 0.3 * float(expected), rtol=1e-6)
    confident = kd_losses(student, teacher, batch, KDConfig(variant="logit"), None, net.cfg)["l_reg"]
    assert float(confident) != pytest.approx(float(got), rel=1e-3)  # the teacher's confident anchors differ
    with pytest.raises(ValueError, match="student's anchor labels"):
        kd_losses(student, teacher, batch, cfg, None, net.cfg)


def test_feature_term_without_boxes_is_zero_but_attached(model):
    net = copy.deepcopy(model).train()
    batch = random_batch(0)
    batch["gt_boxes"] = torch.zeros((2, 0, 8))
    adapter = FeatureAdapter(24, 24)
    preds = net(batch)
    with torch.no_grad():
        t_preds = copy.deepcopy(model).eval()(batch)
    feat = kd_losses(preds, t_preds, batch, KDConfig(variant="feature"), adapter, net.cfg)["feat"]
    assert float(feat.detach()) == 0.0 and feat.requires_grad


def test_feature_term_of_bf16_maps_is_computed_in_float32():
    rng = torch.Generator().manual_seed(0)
    s, t = torch.rand((2, 24, 32, 32), generator=rng), torch.rand((2, 24, 32, 32), generator=rng)
    gt = collate([{"points": np.zeros((0, 9), np.float32), "gt_boxes": BOXES, "gt_labels": LABELS,
                   "frame": "0"}] * 2)["gt_boxes"]
    adapter = identity_adapter(24).requires_grad_(False)
    args = (gt, adapter, tiny_model_config().point_cloud_range, 7)
    full = feature_loss(s, t, *args)
    half = feature_loss(s.bfloat16(), t.bfloat16(), *args)
    assert half.dtype == torch.float32 and float(full) > 0
    assert float(half) == pytest.approx(float(full), rel=0.05)


# ------------------------------------------------------------------------------------------------ label-KD


def _dets(boxes, scores, labels):
    return {"boxes": torch.tensor(boxes, dtype=torch.float32).reshape(-1, 7),
            "scores": torch.tensor(scores, dtype=torch.float32), "labels": torch.tensor(labels, dtype=torch.long)}


def test_merged_set_holds_the_gt_and_only_teacher_boxes_above_tau():
    gt = torch.zeros((2, 2, 8))
    gt[0, 0] = torch.tensor([10, 0, 0, 3.9, 1.6, 1.5, 0.0, 1])  # a car
    gt[0, 1] = torch.tensor([20, 5, 0, 0.8, 0.6, 1.7, 0.0, 2])  # a pedestrian
    gt[1, 0] = torch.tensor([15, -5, 0, 1.8, 0.6, 1.7, 1.0, 3])  # a cyclist; frame 1 has one GT box
    tau = torch.tensor([0.6, 0.5, 0.5])
    frame0 = _dets(
        [[30, 0, 0, 3.9, 1.6, 1.5, 0.5],  # car 0.55 < tau 0.6: dropped
         [30, 8, 0, 0.8, 0.6, 1.7, 0.0],  # pedestrian 0.55 > tau 0.5: kept
         [40, 8, 0, 0.8, 0.6, 1.7, 0.0],  # pedestrian exactly at tau: dropped (strictly above)
         [10.2, 0.1, 0, 3.9, 1.6, 1.5, 0.05],  # a confident duplicate of the GT car: dropped
         [35, -8, 0, 4.0, 1.7, 1.5, 2.0]],  # car 0.9: kept
        [0.55, 0.55, 0.5, 0.95, 0.9], [0, 1, 1, 0, 0])
    frame1 = _dets([[15.1, -5, 0, 1.8, 0.6, 1.7, 1.0], [25, 3, 0, 1.8, 0.6, 1.7, 0.0]], [0.99, 0.7], [2, 2])
    merged = merge_teacher_boxes(gt, [frame0, frame1], tau, duplicate_iou=0.1)
    assert merged.shape == (2, 4, 8)
    torch.testing.assert_close(merged[0, :2], gt[0])  # GT first, unchanged
    torch.testing.assert_close(merged[0, 2, :7], frame0["boxes"][1])
    torch.testing.assert_close(merged[0, 3, :7], frame0["boxes"][4])
    assert merged[0, 2:, 7].tolist() == [2.0, 1.0]  # class id + 1
    torch.testing.assert_close(merged[1, 0], gt[1, 0])
    torch.testing.assert_close(merged[1, 1, :7], frame1["boxes"][1])
    assert merged[1, 2:].abs().sum() == 0  # padding


def test_merged_set_without_gt_or_detections():
    gt = torch.zeros((1, 0, 8))
    merged = merge_teacher_boxes(gt, [_dets([[5, 0, 0, 1, 1, 1, 0]], [0.9], [1])], torch.tensor([0.6, 0.5, 0.5]),
                                 0.1)
    assert merged.shape == (1, 1, 8) and merged[0, 0, 7] == 2.0
    empty = merge_teacher_boxes(gt, [_dets(np.zeros((0, 7)), [], [])], torch.tensor([0.6, 0.5, 0.5]), 0.1)
    assert empty.shape == (1, 0, 8)
    with pytest.raises(ValueError, match="teacher detection sets"):
        merge_teacher_boxes(gt, [], torch.tensor([0.6, 0.5, 0.5]), 0.1)


def test_weighted_loss_scales_the_parts_of_the_plain_detection_loss(model):
    net = copy.deepcopy(model).train()
    batch = random_batch(2)
    preds = net(batch)
    c = net.cfg
    cls_preds, box_preds, dir_preds = flat_anchor_maps(preds, c.num_classes, c.num_dir_bins)
    labels, box_targets = assign_targets(net.anchors, net.anchor_grid, net.anchor_classes, batch["gt_boxes"],
                                         net.matched, net.unmatched)
    reference, ref_parts = detection_loss(
        cls_preds, box_preds, dir_preds, labels, box_targets, net.anchors, num_classes=c.num_classes,
        focal_alpha=c.focal_alpha, focal_gamma=c.focal_gamma, smooth_l1_beta=c.smooth_l1_beta,
        code_weights=net.code_weights, dir_offset=c.dir_offset, num_dir_bins=c.num_dir_bins,
        cls_weight=c.cls_weight, loc_weight=c.loc_weight, dir_weight=c.dir_weight)
    ours, _ = net.weighted_loss(preds, batch["gt_boxes"], 1.0, 1.0)
    assert float(ours.detach()) == pytest.approx(float(reference.detach()), rel=1e-7)
    _, half_parts = net.weighted_loss(preds, batch["gt_boxes"], 0.5, 2.0)
    for key, factor in (("cls", 0.5), ("loc", 2.0), ("dir", 2.0)):
        assert float(half_parts[key].detach()) == pytest.approx(factor * float(ref_parts[key].detach()), rel=1e-6)

# ---------------------------------------------------------------------------------------------- KD config


def test_defaults_are_the_papers():
    cfg = KDConfig()
    w = cfg.weights
    assert (w.reg, w.cls, w.feat, w.l_reg, w.l_cls) == (1.0, 1.0, 0.1, 0.3, 0.001)
    assert cfg.tau == (0.6, 0.5, 0.5) and cfg.teacher_bn_eval is True
    assert cfg.logit_reg_anchors == "teacher_confident" and cfg.logit_score_thresh == 0.5
    assert KDConfig.from_dict(cfg.to_dict()) == cfg


@pytest.mark.parametrize("scale", ["small", "paper"])
def test_shipped_configs_load(scale):
    cfg = load_kd_config(REPO / f"config/kd/{scale}.yaml")
    assert cfg.weights == KDConfig().weights and cfg.tau == (0.6, 0.5, 0.5)
    student = student_train_config(TrainConfig(), cfg)
    assert student.max_epochs_first == cfg.epochs and student.schedule.lr == cfg.lr


@pytest.mark.parametrize("doc, message", [
    ({"variant": "joint", "lambda": 1.0}, "unknown key.*'lambda'"),
    ({"weights": {"l_reg": 0.3, "feature": 0.1}}, "weights.*unknown key.*'feature'"),
    ({"variant": "distil"}, "'variant'.*not one of"),
    ({"tau": [0.6, 1.5, 0.5]}, "'tau'"),
    ({"weights": {"feat": -1}}, "weights.feat"),
    ({"teacher_bn_eval": "yes"}, "teacher_bn_eval.*true or false"),
    ({"logit_reg_anchors": "gt"}, "'logit_reg_anchors'.*not one of teacher_confident, student_positive"),
    ({"epochs": 2.5}, "'epochs'.*int"),
])
def test_bad_keys_name_the_key_and_file(tmp_path, doc, message):
    path = tmp_path / "kd.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match=message) as err:
        load_kd_config(path)
    assert str(path) in str(err.value)


def test_variant_override_and_student_stage():
    cfg = KDConfig().with_variant("label")
    assert cfg.variant == "label" and cfg.terms == {"label"} and cfg.needs_teacher
    assert not KDConfig(variant="init").needs_teacher
    with pytest.raises(ConfigError, match="variant"):
        cfg.with_variant("nope")
    with pytest.raises(ConfigError, match="first-stage"):
        student_train_config(TrainConfig(), cfg, stage="refine")
