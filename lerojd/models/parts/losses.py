"""Anchor-head losses (OpenPCDet AnchorHeadTemplate; docs/pointpillars.md, section 2.4), pure functions.

Per sample, every term is normalised by that sample's number of positive anchors (clamped to >= 1),
then summed over the batch and divided by the batch size. Classification: sigmoid focal loss over
positive and negative anchors (ignored anchors weigh 0), one-hot targets without a background column.
Regression: smooth-L1 on positives, with the angle slot replaced by the sin-difference. Direction:
2-bin softmax cross-entropy on positives.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor

from lerojd.models.parts.targets import assign_targets, limit_period


def sigmoid_focal_loss(logits: Tensor, targets: Tensor, alpha: float, gamma: float) -> Tensor:
    """Elementwise sigmoid focal loss, logits and hard targets (...) in {0, 1} -> loss (...).

    OpenPCDet's alpha_t * pt^gamma * BCE(logits, t) with pt = 1 - p for positives, p for negatives.
    With z = logits for negatives and -logits for positives, pt = sigmoid(z) and BCE = softplus(z),
    which needs fewer elementwise passes (the anchor classification map is the largest loss input).
    """
    z = logits * (1 - 2 * targets)
    alpha_t = (1 - alpha) + targets * (2 * alpha - 1)
    pt = torch.sigmoid(z)
    weight = pt * pt if gamma == 2.0 else pt.pow(gamma)
    return alpha_t * weight * F.softplus(z)


def focal_loss_per_anchor(logits: Tensor, labels: Tensor, alpha: float, gamma: float) -> Tensor:
    """`sigmoid_focal_loss` against the one-hot targets of `labels`, summed over the classes, in fewer passes.

    logits (B, A, K), labels (B, A) int64 (1..K a class, 0 background, -1 ignored: counted as background,
    the caller weighs it 0) -> (B, A). Every class column is first scored as a negative,
    (1 - alpha) p^gamma softplus(x); the few positive entries (one per positive anchor) then swap their
    negative term for the positive one, alpha (1 - p)^gamma softplus(-x). Over the anchor map this is a
    sigmoid, a softplus and two products instead of `sigmoid_focal_loss`'s eight elementwise passes.
    """
    p = torch.sigmoid(logits)
    s = F.softplus(logits)  # BCE against a 0 target
    pg = p * p if gamma == 2.0 else p.pow(gamma)
    loss = (pg * s).sum(dim=-1) * (1 - alpha)
    b, a = (labels > 0).nonzero(as_tuple=True)
    k = labels[b, a] - 1
    x = logits[b, a, k]
    q = 1 - p[b, a, k]
    pos = alpha * (q * q if gamma == 2.0 else q.pow(gamma)) * F.softplus(-x)
    neg = (1 - alpha) * pg[b, a, k] * s[b, a, k]
    return loss.index_put((b, a), pos - neg, accumulate=True)


def smooth_l1(diff: Tensor, beta: float) -> Tensor:
    """0.5 x^2 / beta where |x| < beta, else |x| - 0.5 beta (elementwise)."""
    a = diff.abs()
    return torch.where(a < beta, 0.5 * a * a / beta, a - 0.5 * beta)


def add_sin_difference(pred: Tensor, target: Tensor) -> tuple[Tensor, Tensor]:
    """(..., 7) encodings -> copies whose angle slots are sin(p)cos(t) and cos(p)sin(t), so that the
    difference of the slots is sin(p - t): 0 for headings that differ by pi (the direction head decides)."""
    p, t = pred[..., 6:7], target[..., 6:7]
    pred = torch.cat([pred[..., :6], torch.sin(p) * torch.cos(t)], dim=-1)
    target = torch.cat([target[..., :6], torch.cos(p) * torch.sin(t)], dim=-1)
    return pred, target


def direction_targets(anchors: Tensor, box_targets: Tensor, dir_offset: float, num_bins: int) -> Tensor:
    """Direction bin of each GT heading: floor(limit_period(yaw_gt - offset, 0, 2 pi) / (2 pi / bins)).

    anchors (..., 7), box_targets (..., 7) encoded against them -> (...) int64 in 0..bins-1.
    """
    yaw = box_targets[..., 6] + anchors[..., 6]
    offset_rot = limit_period(yaw - dir_offset, 0.0, 2 * math.pi)
    return torch.floor(offset_rot / (2 * math.pi / num_bins)).long().clamp(0, num_bins - 1)


def detection_loss(cls_preds: Tensor, box_preds: Tensor, dir_preds: Tensor, labels: Tensor, box_targets: Tensor,
                   anchors: Tensor, *, num_classes: int, focal_alpha: float, focal_gamma: float,
                   smooth_l1_beta: float, code_weights: Tensor, dir_offset: float, num_dir_bins: int,
                   cls_weight: float, loc_weight: float, dir_weight: float) -> tuple[Tensor, dict[str, Tensor]]:
    """Total loss and its parts.

    Args:
        cls_preds (B, A, K), box_preds (B, A, 7), dir_preds (B, A, bins): flattened head outputs.
        labels (B, A) int64 (-1 ignore, 0 background, 1..K), box_targets (B, A, 7) encoded.
        anchors (A, 7).
    Returns:
        scalar loss, {"cls", "loc", "dir"} scalar tensors (already weighted).
    """
    if cls_preds.shape[-1] != num_classes:
        raise ValueError(f"cls_preds has {cls_preds.shape[-1]} class columns, expected num_classes {num_classes}")
    batch = max(cls_preds.shape[0], 1)
    positives = labels > 0
    cared = labels >= 0
    normaliser = positives.sum(dim=1, keepdim=True).clamp(min=1).to(cls_preds.dtype)  # (B, 1)

    # 1. classification: focal loss, weight 1 on positives and negatives, 0 on ignored anchors
    cls_w = cared.to(cls_preds.dtype) / normaliser
    cls_loss = (focal_loss_per_anchor(cls_preds, labels, focal_alpha, focal_gamma) * cls_w).sum() / batch

    # 2. box regression with the sin-difference, and 3. the direction classifier, both on positives only
    #    (every other anchor has weight 0, so gathering the positives first gives the same loss and gradient)
    b_idx, a_idx = positives.nonzero(as_tuple=True)
    reg_w = 1.0 / normaliser[b_idx, 0]
    tgt = box_targets[b_idx, a_idx]
    pred_s, tgt_s = add_sin_difference(box_preds[b_idx, a_idx], tgt)
    # the code weights scale the difference before the smooth-L1, as OpenPCDet's WeightedSmoothL1Loss does
    loc = smooth_l1((pred_s - tgt_s) * code_weights, smooth_l1_beta)
    loc_loss = (loc.sum(dim=-1) * reg_w).sum() / batch
    dir_t = direction_targets(anchors[a_idx], tgt, dir_offset, num_dir_bins)
    ce = F.cross_entropy(dir_preds[b_idx, a_idx], dir_t, reduction="none")
    dir_loss = (ce * reg_w).sum() / batch

    parts = {"cls": cls_loss * cls_weight, "loc": loc_loss * loc_weight, "dir": dir_loss * dir_weight}
    return parts["cls"] + parts["loc"] + parts["dir"], parts


def flat_anchor_maps(preds: dict[str, Tensor], num_classes: int, num_dir_bins: int) -> tuple[Tensor, Tensor, Tensor]:
    """An anchor head's maps -> (B, N_anchors, K), (B, N_anchors, 7), (B, N_anchors, bins) in the anchor order."""
    b = preds["cls"].shape[0]
    return (preds["cls"].reshape(b, -1, num_classes), preds["box"].reshape(b, -1, 7),
            preds["dir"].reshape(b, -1, num_dir_bins))


@torch.no_grad()
def anchor_targets(model: torch.nn.Module, gt_boxes: Tensor) -> tuple[Tensor, Tensor]:
    """`assign_targets` of an anchor-head detector (its buffers from
    lerojd.models.parts.anchors.register_anchor_buffers) against gt_boxes (B, G, 8) -> labels (B, N_anchors)
    (-1 ignored, 0 background, 1..K), box targets (B, N_anchors, 7)."""
    return assign_targets(model.anchors, model.anchor_grid, model.anchor_classes, gt_boxes, model.matched,
                          model.unmatched)


def anchor_head_loss(model: torch.nn.Module, preds: dict[str, Tensor], gt_boxes: Tensor, lambda_cls: float = 1.0,
                     lambda_reg: float = 1.0) -> tuple[Tensor, dict[str, Tensor]]:
    """`detection_loss` of an anchor-head detector (its buffers from
    lerojd.models.parts.anchors.register_anchor_buffers, its config `model.cfg`) against gt_boxes (B, G, 8), the
    cls part scaled by lambda_cls and the loc and dir parts by lambda_reg (lerojd.kd's L_cls and L_reg; 1 and 1
    for plain training)."""
    c = model.cfg
    cls_preds, box_preds, dir_preds = flat_anchor_maps(preds, c.num_classes, c.num_dir_bins)
    labels, box_targets = anchor_targets(model, gt_boxes)
    return detection_loss(
        cls_preds, box_preds, dir_preds, labels, box_targets, model.anchors, num_classes=c.num_classes,
        focal_alpha=c.focal_alpha, focal_gamma=c.focal_gamma, smooth_l1_beta=c.smooth_l1_beta,
        code_weights=model.code_weights, dir_offset=c.dir_offset, num_dir_bins=c.num_dir_bins,
        cls_weight=c.cls_weight * lambda_cls, loc_weight=c.loc_weight * lambda_reg,
        dir_weight=c.dir_weight * lambda_reg)
