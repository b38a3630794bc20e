"""Losses: sin-difference, focal loss, smooth-L1, direction bins, per-sample normalisation."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from lerojd.models.parts.losses import (
    add_sin_difference,
    detection_loss,
    direction_targets,
    sigmoid_focal_loss,
    smooth_l1,
)

WEIGHTS = dict(num_classes=3, focal_alpha=0.25, focal_gamma=2.0, smooth_l1_beta=1 / 9,
               code_weights=torch.ones(7), dir_offset=0.78539, num_dir_bins=2, cls_weight=1.0, loc_weight=2.0,
               dir_weight=0.2)


def test_sin_difference_is_sin_of_the_angle_difference():
    g = torch.Generator().manual_seed(0)
    p, t = torch.randn(100, 7, generator=g) * 3, torch.randn(100, 7, generator=g) * 3
    ps, ts = add_sin_difference(p, t)
    torch.testing.assert_close(ps[:, 6] - ts[:, 6], torch.sin(p[:, 6] - t[:, 6]))
    assert torch.equal(ps[:, :6], p[:, :6]) and torch.equal(ts[:, :6], t[:, :6])
    # a heading off by pi, or by 2 pi, costs nothing: the direction classifier decides the half-turn
    flipped = t.clone()
    flipped[:, 6] = t[:, 6] + math.pi
    ps, ts = add_sin_difference(flipped, t)
    assert (ps[:, 6] - ts[:, 6]).abs().max() < 1e-5


def test_focal_loss_matches_its_definition():
    g = torch.Generator().manual_seed(0)
    x = torch.randn(500, generator=g) * 6
    t = (torch.rand(500, generator=g) < 0.3).float()
    p = torch.sigmoid(x)
    pt = t * (1 - p) + (1 - t) * p
    ref = (t * 0.25 + (1 - t) * 0.75) * pt**2 * F.binary_cross_entropy_with_logits(x, t, reduction="none")
    torch.testing.assert_close(sigmoid_focal_loss(x, t, 0.25, 2.0), ref)
    # confident right answers cost almost nothing, confident wrong ones a lot
    assert sigmoid_focal_loss(torch.tensor([8.0]), torch.tensor([1.0]), 0.25, 2.0) < 1e-6
    assert sigmoid_focal_loss(torch.tensor([8.0]), torch.tensor([0.0]), 0.25, 2.0) > 5


def test_smooth_l1_is_continuous_at_beta():
    beta = 1 / 9
    x = torch.tensor([0.0, beta / 2, beta - 1e-6, beta + 1e-6, 1.0, -1.0])
    y = smooth_l1(x, beta)
    torch.testing.assert_close(y[2], y[3], atol=1e-5, rtol=0)
    torch.testing.assert_close(y[[0, 1, 4, 5]], torch.tensor([0.0, 0.5 * (beta / 2) ** 2 / beta, 1 - beta / 2,
                                                              1 - beta / 2]))


def test_direction_bins():
    anchors = torch.zeros(4, 7)
    targets = torch.zeros(4, 7)
    targets[:, 6] = torch.tensor([0.0, 1.0, math.pi, -1.0])  # floor(((yaw - 0.785) mod 2 pi) / pi)
    assert direction_targets(anchors, targets, 0.78539, 2).tolist() == [1, 0, 0, 1]


def make_inputs(g, b=2, a=50):
    cls = torch.randn(b, a, 3, generator=g, requires_grad=True)
    box = torch.randn(b, a, 7, generator=g, requires_grad=True)
    dir_ = torch.randn(b, a, 2, generator=g, requires_grad=True)
    labels = torch.randint(-1, 4, (b, a), generator=g)
    targets = torch.randn(b, a, 7, generator=g) * (labels > 0)[..., None]
    anchors = torch.randn(a, 7, generator=g)
    return cls, box, dir_, labels, targets, anchors


def test_loss_is_normalised_per_sample_and_ignores_ignored_anchors():
    g = torch.Generator().manual_seed(0)
    cls, box, dir_, labels, targets, anchors = make_inputs(g, b=1)
    one, parts = detection_loss(cls, box, dir_, labels, targets, anchors, **WEIGHTS)
    assert set(parts) == {"cls", "loc", "dir"}
    torch.testing.assert_close(one, parts["cls"] + parts["loc"] + parts["dir"])
    # the same sample twice in a batch: the same loss (normalised per sample, then by the batch size)
    two, _ = detection_loss(*(torch.cat([x, x]) for x in (cls, box, dir_, labels, targets)), anchors, **WEIGHTS)
    torch.testing.assert_close(one, two)
    # ignored anchors (-1) get no gradient; negatives get no box or direction gradient
    one.backward()
    assert cls.grad[labels == -1].abs().max() == 0
    assert box.grad[labels <= 0].abs().max() == 0 and dir_.grad[labels <= 0].abs().max() == 0
    assert box.grad[labels > 0].abs().max() > 0


def test_a_frame_without_objects_only_has_a_classification_loss():
    g = torch.Generator().manual_seed(0)
    cls, box, dir_, labels, targets, anchors = make_inputs(g, b=1)
    labels = torch.zeros_like(labels)
    loss, parts = detection_loss(cls, box, dir_, labels, targets * 0, anchors, **WEIGHTS)
    assert parts["loc"] == 0 and parts["dir"] == 0 and parts["cls"] > 0
    assert torch.isfinite(loss)


def test_focal_loss_per_anchor_equals_the_elementwise_definition_summed_over_classes():
    from lerojd.models.parts.losses import focal_loss_per_anchor

    gen = torch.Generator().manual_seed(0)
    logits = (torch.randn(2, 50, 3, generator=gen) * 4).requires_grad_(True)
    labels = torch.randint(-1, 4, (2, 50), generator=gen)
    for gamma in (2.0, 1.5):
        one_hot = torch.nn.functional.one_hot(labels.clamp(min=0), 4)[..., 1:].float()
        ref = sigmoid_focal_loss(logits, one_hot, 0.25, gamma).sum(dim=-1)
        got = focal_loss_per_anchor(logits, labels, 0.25, gamma)
        torch.testing.assert_close(got, ref)
        g_ref, = torch.autograd.grad(ref.sum(), logits)
        g_got, = torch.autograd.grad(got.sum(), logits)
        torch.testing.assert_close(g_got, g_ref)


def test_code_weights_scale_the_difference_before_the_smooth_l1():
    """OpenPCDet's WeightedSmoothL1Loss: smooth_l1(w * d), not smooth_l1(d) * w (they differ unless w = 1)."""
    g = torch.Generator().manual_seed(1)
    cls, box, dir_, labels, targets, anchors = make_inputs(g, b=2, a=60)
    weights = torch.tensor([1.0, 0.5, 3.0, 1.0, 1.0, 0.25, 2.0])  # an angle weight of 2, others non-unit too
    beta = 1 / 9
    _, parts = detection_loss(cls, box, dir_, labels, targets, anchors,
                              **{**WEIGHTS, "code_weights": weights, "loc_weight": 1.0})
    # independent: per positive anchor, the 6 plain differences and sin(p - t) for the angle, weighted,
    # torch's own smooth-L1, then per-sample normalisation by the positives and the mean over the batch
    expected, after = 0.0, 0.0
    for s in range(2):
        pos = labels[s] > 0
        p, t = box[s, pos].detach(), targets[s, pos]
        diff = torch.cat([p[:, :6] - t[:, :6], torch.sin(p[:, 6:] - t[:, 6:])], dim=1)
        n = max(int(pos.sum()), 1)
        expected += F.smooth_l1_loss(diff * weights, torch.zeros_like(diff), beta=beta, reduction="sum") / n
        after += (F.smooth_l1_loss(diff, torch.zeros_like(diff), beta=beta, reduction="none") * weights).sum() / n
    torch.testing.assert_close(parts["loc"].detach(), expected / 2, rtol=1e-5, atol=1e-6)
    assert abs(float(after - expected)) > 0.01 * float(expected)  # the inputs tell the two orders apart
