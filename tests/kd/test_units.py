"""KD pieces by hand (lerojd/kd): RoI align over a range that is not square, the logit-KD threshold at its exact
value, and the student's schedule."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lerojd.kd import KDConfig, student_train_config
from lerojd.kd.losses import confident_anchors, logit_reg_loss
from lerojd.training.config import TrainConfig
from tests.kd.test_roi_align import align, slow_roi_align


def test_roi_align_over_a_range_longer_than_wide():
    pcr = (0.0, -3.0, -3.0, 8.0, 3.0, 2.0)  # 8 m along x, 6 m along y: 1 m x 0.75 m cells on an 8 x 8 map
    rng = np.random.default_rng(3)
    features = rng.normal(size=(1, 2, 8, 8))
    boxes = np.column_stack([rng.uniform(1, 7, 6), rng.uniform(-2, 2, 6), np.zeros(6), rng.uniform(1, 3, 6),
                             rng.uniform(0.5, 2, 6), np.ones(6), rng.uniform(-3, 3, 6)])
    out = align(features, boxes, np.zeros(6, dtype=np.int64), grid=3, pcr=pcr).numpy()
    np.testing.assert_allclose(out, slow_roi_align(features, boxes, np.zeros(6, dtype=np.int64), pcr, 3), atol=1e-10)


def test_an_anchor_whose_teacher_probability_equals_the_threshold_is_distilled():
    s = torch.tensor([0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).view(1, 1, 1, 7)
    t = torch.zeros(1, 1, 1, 7)
    logit = torch.full((1, 1, 1, 1), 0.3)
    thresh = float(torch.sigmoid(logit))  # ">= threshold", the threshold being this float32 probability
    kw = {"beta": 1 / 9, "code_weights": torch.ones(7)}
    at = confident_anchors(logit, num_classes=1, score_thresh=thresh)
    assert float(logit_reg_loss(s, t, at, **kw)) == pytest.approx(0.5 - 0.5 / 9)
    above = float(np.nextafter(np.float32(thresh), np.float32(1)))  # the next float32 up
    assert float(logit_reg_loss(s, t, confident_anchors(logit, num_classes=1, score_thresh=above), **kw)) == 0.0


def test_a_student_trains_with_the_kd_configs_epochs_and_peak_lr_only():
    train = TrainConfig(max_epochs_first=125, max_epochs_refine=30, patience=7)
    student = student_train_config(train, KDConfig(epochs=40, lr=0.0007))
    assert (student.max_epochs_first, student.schedule.lr) == (40, 0.0007)
    assert (student.max_epochs_refine, student.patience) == (30, 7)
    assert student.schedule.div_factor == train.schedule.div_factor
