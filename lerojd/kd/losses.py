"""The KD loss terms as pure functions (paper Sec. 3.1 and supplementary "Derivation of KD-losses";
what the paper, the release and SparseKD do: docs/distillation.md, sections 2-4).

Head maps are the detector's raw outputs: cls (B, H, W, A*K) logits, box (B, H, W, A*7) encodings
(ResidualCoder, relative to the anchors), A anchors per location, K classes, channels in the anchors'
(y, x, class, rotation) order. Boxes are (x, y, z, l, w, h, yaw), radar frame, m and rad.

- logit-KD regression `logit_reg_loss`: the detector's box-regression loss with the teacher's encodings as
  targets, smooth-L1 (beta of the model) on the sin-difference encodings, code weights applied to the
  difference before the smooth-L1 (OpenPCDet's WeightedSmoothL1Loss), on a set of anchors; per sample
  normalised by its number of such anchors (>= 1), summed over the batch and divided by B, as the detector
  normalises by its positive anchors. The set (`KDConfig.logit_reg_anchors`): the anchors the teacher
  scores >= a threshold (`confident_anchors`) or, as the release, the student's positive anchors of its
  target assignment (`positive_anchors`; docs/deviations.md, section 4.1).
- logit-KD classification `logit_cls_loss`: squared differences of the sigmoid class probabilities, summed
  over the A*K anchor-class channels of a BEV location and averaged over the B*H*W locations (the
  release's normaliser, and the paper's eq. A2: an expectation over locations of a norm over the
  channels); no mask (the paper names none, the release's masks were off); a student map of another size
  is first resized bilinearly to the teacher's (the paper's kappa).
- feature-KD `feature_loss`: mean squared difference between the rotated-RoI-aligned (G x G) features of
  the student's last BEV map, resized to the teacher's if needed and passed through the adapter (paper:
  psi(phi(kappa(f_s)))), and those of the teacher's map, on the ground-truth boxes; mean over boxes,
  channels and bins (SparseKD's MSE), 0 for a batch without boxes.
- label-KD `merge_teacher_boxes`: the ground-truth set extended by the teacher's detections above the
  per-class thresholds tau, less those that duplicate a GT box (rotated BEV IoU); it replaces the GT set
  of the detection loss.

The paper writes L2 norms under an expectation; like SparseKD (its source) these are squared errors: per
location summed over the channels for L_l-cls, the mean over boxes, channels and bins for L_feat.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lerojd.kd.roi_align import rotated_roi_align
from lerojd.models.parts.losses import add_sin_difference, smooth_l1
from lerojd.ops.rotated_iou import bev_from_sensor_boxes, rotated_iou_bev


def _check_same_shape(a: Tensor, b: Tensor, what: str) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{what}: student {tuple(a.shape)} and teacher {tuple(b.shape)} maps differ")


def confident_anchors(teacher_cls: Tensor, num_classes: int, score_thresh: float) -> Tensor:
    """Bool (B, N_anchors): the teacher's max sigmoid class probability of the anchor is >= score_thresh."""
    b = teacher_cls.shape[0]
    return torch.sigmoid(teacher_cls.reshape(b, -1, num_classes)).max(dim=-1).values >= score_thresh


def positive_anchors(labels: Tensor) -> Tensor:
    """Bool (B, N_anchors): the student's positive anchors, from its target labels (B, N_anchors) (-1 ignored,
    0 background, 1..K; `lerojd.models.parts.losses.anchor_targets`). The release's `box_cls_labels > 0`."""
    return labels > 0


def logit_reg_loss(student_box: Tensor, teacher_box: Tensor, anchors: Tensor, *, beta: float,
                   code_weights: Tensor) -> Tensor:
    """L_l-reg (supplementary eq. A1), unweighted scalar.

    student_box, teacher_box (B, H, W, A*7) encodings of the same anchors; anchors (B, N_anchors) bool, the
    anchors to regress (`confident_anchors` or `positive_anchors`); code_weights (7,).
    """
    _check_same_shape(student_box, teacher_box, "logit-KD regression (it needs the same anchor grid)")
    b = student_box.shape[0]
    n_anchors = student_box[0].numel() // 7
    if anchors.shape != (b, n_anchors):
        raise ValueError(f"logit-KD regression: an anchor mask of shape {tuple(anchors.shape)} for "
                         f"{b} x {n_anchors} anchors")
    normaliser = anchors.sum(dim=1).clamp(min=1).to(student_box.dtype)  # (B,)
    b_idx, a_idx = anchors.nonzero(as_tuple=True)
    pred, target = add_sin_difference(student_box.reshape(b, -1, 7)[b_idx, a_idx],
                                      teacher_box.reshape(b, -1, 7)[b_idx, a_idx].to(student_box.dtype))
    per_anchor = smooth_l1((pred - target) * code_weights, beta).sum(dim=-1)
    return (per_anchor / normaliser[b_idx]).sum() / max(b, 1)


def _resize_like(x: Tensor, size: tuple[int, int], channels_last: bool) -> Tensor:
    """Bilinear resize of a map to (H, W) = size; `channels_last`: x is (B, H, W, C), else (B, C, H, W)."""
    if channels_last:
        x = x.permute(0, 3, 1, 2)
    x = F.interpolate(x, size=size, mode="bilinear", align_corners=False)
    return x.permute(0, 2, 3, 1) if channels_last else x


def logit_cls_loss(student_cls: Tensor, teacher_cls: Tensor) -> Tensor:
    """L_l-cls (supplementary eq. A2), unweighted scalar: sum over the channels (A*K) of
    (kappa(sigmoid(s)) - sigmoid(t))^2, averaged over the B*H*W locations of the teacher's map.

    student_cls (B, Hs, Ws, A*K), teacher_cls (B, Ht, Wt, A*K) logits; the student's probabilities are
    resized to (Ht, Wt) when the sizes differ. The release's normaliser (its mask is (B, H, W), the sum
    over every channel divided by its sum): a location's term does not shrink as A*K grows, which a mean
    over every element (an 18th of it at A*K = 18) would do (docs/distillation.md, section 2).
    """
    if student_cls.shape[0] != teacher_cls.shape[0] or student_cls.shape[3] != teacher_cls.shape[3]:
        raise ValueError(f"logit-KD classification: student {tuple(student_cls.shape)} and teacher "
                         f"{tuple(teacher_cls.shape)} need the same batch and anchors x classes")
    p_s = torch.sigmoid(student_cls)
    if p_s.shape[1:3] != teacher_cls.shape[1:3]:
        p_s = _resize_like(p_s, tuple(teacher_cls.shape[1:3]), channels_last=True)
    squared = (p_s - torch.sigmoid(teacher_cls).to(p_s.dtype)) ** 2
    return squared.sum(dim=-1).mean()


def gt_rois(gt_boxes: Tensor) -> tuple[Tensor, Tensor]:
    """Batch ground truth (B, G, 8) (box + class 1..K, 0 = padding) -> boxes (N, 7), sample index (N,)."""
    valid = gt_boxes[..., 7] > 0
    b_idx, g_idx = valid.nonzero(as_tuple=True)
    return gt_boxes[b_idx, g_idx, :7], b_idx


def feature_loss(student_features: Tensor, teacher_features: Tensor, gt_boxes: Tensor, adapter: nn.Module,
                 point_cloud_range: tuple[float, ...], grid: int) -> Tensor:
    """L_feat (supplementary eq. A3), unweighted scalar.

    student_features (B, Cs, Hs, Ws) and teacher_features (B, Ct, Ht, Wt): last BEV maps (any float dtype;
    the loss is computed in float32), both covering `point_cloud_range`; adapter: (B, Cs, Ht, Wt) ->
    (B, Ct, Ht, Wt); gt_boxes (B, G, 8) radar frame.
    """
    f_s, teacher_features = student_features.float(), teacher_features.float()  # bf16 maps: the loss in fp32
    if f_s.shape[2:] != teacher_features.shape[2:]:
        f_s = _resize_like(f_s, tuple(teacher_features.shape[2:]), channels_last=False)
    f_s = adapter(f_s)
    _check_same_shape(f_s, teacher_features, "feature-KD (adapter output vs teacher features)")
    boxes, b_idx = gt_rois(gt_boxes)
    if boxes.shape[0] == 0:
        return f_s.sum() * 0.0  # no boxes: nothing to mimic, but the graph (and the adapter) stays attached
    pooled_s = rotated_roi_align(f_s, boxes, b_idx, point_cloud_range, grid)
    pooled_t = rotated_roi_align(teacher_features, boxes, b_idx, point_cloud_range, grid)
    return F.mse_loss(pooled_s, pooled_t)


def merge_teacher_boxes(gt_boxes: Tensor, detections: list[dict[str, Tensor]], tau: Tensor,
                        duplicate_iou: float) -> Tensor:
    """Label-KD's adapted ground truth (paper Sec. 3.1, "Label-KD"): GT plus the teacher's confident boxes.

    Args:
        gt_boxes: (B, G, 8) (box, class id + 1; zero rows pad), radar frame.
        detections: B dicts {"boxes": (D, 7), "scores": (D,), "labels": (D,) 0..K-1} of the teacher
            (after its post-processing: score threshold and NMS).
        tau: (K,) per-class thresholds; a detection is kept if its score > tau[label] ...
        duplicate_iou: ... and its robust rotated BEV IoU with every GT box of the frame is <= this.
    Returns:
        (B, G', 8) in the same layout: each frame's GT rows first (so GT wins assignment ties), then its
        kept teacher boxes, zero rows padding.
    """
    if len(detections) != gt_boxes.shape[0]:
        raise ValueError(f"{len(detections)} teacher detection sets for a batch of {gt_boxes.shape[0]}")
    tau = tau.to(gt_boxes.device)
    frames = []
    for sample, det in zip(gt_boxes, detections, strict=True):
        gt = sample[sample[:, 7] > 0]
        boxes = det["boxes"].to(gt_boxes.dtype)
        labels = det["labels"].long()
        keep = det["scores"] > tau[labels]
        if keep.any() and gt.shape[0]:
            iou = rotated_iou_bev(bev_from_sensor_boxes(boxes), bev_from_sensor_boxes(gt[:, :7]), robust=True)
            keep &= (iou <= duplicate_iou).all(dim=1)
        extra = torch.cat([boxes[keep], (labels[keep] + 1).to(gt_boxes.dtype)[:, None]], dim=1)
        frames.append(torch.cat([gt, extra], dim=0))
    out = gt_boxes.new_zeros((gt_boxes.shape[0], max((len(f) for f in frames), default=0), 8))
    for i, f in enumerate(frames):
        out[i, : len(f)] = f
    return out
