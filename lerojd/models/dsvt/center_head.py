"""CenterHead (OpenPCDet, the IoU-aware version of DSVT's configuration): maps, losses and decoding
(docs/dsvt.md, sections 1.7, 2 and 3).

Maps: a shared Conv3x3 + BN + ReLU, then one separate head per output, (num_conv - 1) x [Conv3x3 + BN + ReLU]
and a final Conv3x3 with bias (the heads' hidden convs run fused, see `CenterHead`): "hm" (K class logits,
bias -2.19), "center" (2: sub-cell offset), "center_z"
(1: z in m), "dim" (3: log l, w, h), "rot" (2: cos, sin of the yaw) and "iou" (1: predicted IoU mapped to
[-1, 1]). Regression heads are Kaiming-normal initialised with zero bias.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lerojd.models.dsvt.center_targets import CenterTargets
from lerojd.models.parts.postprocess import rotated_nms
from lerojd.ops.rotated_iou import bev_from_sensor_boxes, rotated_intersection_bev_aligned

REGRESSION_MAPS = ("center", "center_z", "dim", "rot")  # concatenated, they are the 8 codes of the targets


class CenterHead(nn.Module):
    """(B, C_in, H, W) -> {"center", "center_z", "dim", "rot"[, "iou"], "hm"} maps (B, c_out, H, W).

    The separate heads all read the shared conv's output, so the hidden convs of the heads with the same
    number of convs run as one stack: a Conv3x3 C -> g C, then grouped Conv3x3s (g groups), each with
    BatchNorm and ReLU. Head i owns channels [i C, (i + 1) C) of the stack, which is the same function as g
    separate heads (BatchNorm is per channel), computed in fewer, larger convolutions.
    """

    def __init__(self, in_channels: int, num_classes: int, channels: int, num_hm_conv: int, head_num_conv: int,
                 hm_init_bias: float, iou_head: bool, bn_eps: float, bn_momentum: float):
        super().__init__()
        self.channels = channels
        self.shared = nn.Sequential(nn.Conv2d(in_channels, channels, 3, padding=1, bias=False),
                                    nn.BatchNorm2d(channels, bn_eps, bn_momentum), nn.ReLU())
        outputs = {"center": 2, "center_z": 1, "dim": 3, "rot": 2, **({"iou": 1} if iou_head else {}),
                   "hm": num_classes}
        convs = {name: num_hm_conv if name == "hm" else head_num_conv for name in outputs}
        self.groups = [[n for n in outputs if convs[n] == k] for k in sorted(set(convs.values()))]
        self.hidden = nn.ModuleList()
        for names in self.groups:
            g, c, layers = len(names), channels, []
            for i in range(convs[names[0]] - 1):
                first = i == 0  # C -> g C, then grouped g C -> g C
                layers += [nn.Conv2d(c if first else g * c, g * c, 3, padding=1, bias=False, groups=1 if first else g),
                           nn.BatchNorm2d(g * c, bn_eps, bn_momentum), nn.ReLU()]
            self.hidden.append(nn.Sequential(*layers))
        self.final = nn.ModuleDict({n: nn.Conv2d(channels, c_out, 3, padding=1) for n, c_out in outputs.items()})
        self._init_weights(hm_init_bias)

    @torch.no_grad()
    def _init_weights(self, hm_init_bias: float) -> None:
        """OpenPCDet's SeparateHead: the heatmap's last bias is the prior, its other weights PyTorch's default;
        every conv of a regression head (its rows of the fused stack) Kaiming-normal, biases zero."""
        nn.init.constant_(self.final["hm"].bias, hm_init_bias)
        for names, hidden in zip(self.groups, self.hidden, strict=True):
            convs = [m for m in hidden if isinstance(m, nn.Conv2d)]
            for i, name in enumerate(names):
                if name == "hm":
                    continue
                nn.init.kaiming_normal_(self.final[name].weight)
                nn.init.zeros_(self.final[name].bias)
                rows = slice(i * self.channels, (i + 1) * self.channels)
                for conv in convs:  # fan-in of a slice = that of a separate head's conv
                    conv.weight[rows] = nn.init.kaiming_normal_(torch.empty_like(conv.weight[rows]))

    def forward(self, x: Tensor) -> dict[str, Tensor]:
        x = self.shared(x)
        out = {}
        for names, hidden in zip(self.groups, self.hidden, strict=True):
            y = hidden(x)
            for i, name in enumerate(names):
                part = y if len(hidden) == 0 else y[:, i * self.channels:(i + 1) * self.channels]
                out[name] = self.final[name](part)
        return out


def gather_cells(maps: Tensor, index: Tensor) -> Tensor:
    """maps (B, C, H, W), index (B, M) cells y * W + x -> (B, M, C)."""
    b, c = maps.shape[:2]
    return maps.reshape(b, c, -1).gather(2, index[:, None, :].expand(-1, c, -1)).transpose(1, 2)


def focal_heatmap_loss(logits: Tensor, target: Tensor) -> Tensor:
    """CenterNet's penalty-reduced focal loss (OpenPCDet FocalLossCenterNet), summed and divided by the number
    of peak cells (target == 1) in the batch, at least 1. p = clamp(sigmoid, 1e-4, 1 - 1e-4):
    -log(p) (1 - p)^2 at peaks, -log(1 - p) p^2 (1 - t)^4 elsewhere."""
    p = torch.sigmoid(logits.float()).clamp(1e-4, 1 - 1e-4)
    peak = target == 1
    pos = torch.log(p) * (1 - p) ** 2
    neg = torch.log(1 - p) * p ** 2 * (1 - target) ** 4
    loss = torch.where(peak, pos, neg).sum()
    return -loss / peak.sum().clamp(min=1)


def boxes_at_cells(codes: Tensor, index: Tensor, width: int, point_cloud_range: tuple[float, ...],
                   cell: tuple[float, float]) -> Tensor:
    """Decoded boxes (..., 7) radar frame of regression codes (..., 8) predicted at cells `index` (...)."""
    x = (index % width).to(codes.dtype) + codes[..., 0]
    y = torch.div(index, width, rounding_mode="floor").to(codes.dtype) + codes[..., 1]
    yaw = torch.atan2(codes[..., 7], codes[..., 6])
    return torch.stack([x * cell[0] + point_cloud_range[0], y * cell[1] + point_cloud_range[1], codes[..., 2],
                        *codes[..., 3:6].exp().unbind(-1), yaw], dim=-1)


def paired_iou_3d(a: Tensor, b: Tensor) -> Tensor:
    """3D IoU (P,) of box pairs a[i], b[i] (P, 7) radar frame: rotated BEV intersection x height overlap."""
    if a.shape[0] == 0:
        return a.new_zeros(0)
    inter_bev = rotated_intersection_bev_aligned(bev_from_sensor_boxes(a), bev_from_sensor_boxes(b), robust=True)
    top = torch.minimum(a[:, 2] + a[:, 5] / 2, b[:, 2] + b[:, 5] / 2)
    bottom = torch.maximum(a[:, 2] - a[:, 5] / 2, b[:, 2] - b[:, 5] / 2)
    inter = inter_bev.to(a.dtype) * (top - bottom).clamp(min=0)
    union = a[:, 3] * a[:, 4] * a[:, 5] + b[:, 3] * b[:, 4] * b[:, 5] - inter
    return (inter / union.clamp(min=1e-9)).clamp(0, 1)


def axis_aligned_diou(a: Tensor, b: Tensor) -> Tensor:
    """OpenPCDet's bbox3d_overlaps_diou (P,): the IoU of the axis-aligned boxes (yaw ignored) minus the squared
    centre distance over the squared diagonal of the enclosing box, clamped to [-1, 1]. Differentiable."""
    a_lo, a_hi = a[:, :3] - a[:, 3:6] / 2, a[:, :3] + a[:, 3:6] / 2
    b_lo, b_hi = b[:, :3] - b[:, 3:6] / 2, b[:, :3] + b[:, 3:6] / 2
    inter = (torch.minimum(a_hi, b_hi) - torch.maximum(a_lo, b_lo)).clamp(min=0).prod(dim=1)
    union = a[:, 3:6].prod(dim=1) + b[:, 3:6].prod(dim=1) - inter
    outer = (torch.maximum(a_hi, b_hi) - torch.minimum(a_lo, b_lo)).clamp(min=0)
    centre = ((a[:, :3] - b[:, :3]) ** 2).sum(dim=1)
    return (inter / union - centre / (outer ** 2).sum(dim=1)).clamp(-1, 1)


def center_loss(preds: dict[str, Tensor], targets: CenterTargets, *, code_weights: Tensor, cls_weight: float,
                loc_weight: float, iou_reg_loss: bool, point_cloud_range: tuple[float, ...],
                cell: tuple[float, float]) -> tuple[Tensor, dict[str, Tensor]]:
    """Heatmap focal loss, masked L1 on the 8 codes (per code, summed over objects / their number, weighed by
    `code_weights`), the IoU loss (L1 between "iou" and 2 IoU3D(prediction, box) - 1, prediction detached) and
    the DIoU loss; preds float32 maps -> (total, {"hm", "loc", "iou", "iou_reg"})."""
    parts = {"hm": focal_heatmap_loss(preds["hm"], targets.heatmap) * cls_weight}
    index, mask = targets.index, targets.mask
    num = mask.sum().clamp(min=1).to(torch.float32)
    codes = gather_cells(torch.cat([preds[k] for k in REGRESSION_MAPS], dim=1), index)  # (B, M, 8)
    l1 = ((codes - targets.codes).abs() * mask[..., None]).sum(dim=(0, 1)) / num
    parts["loc"] = (l1 * code_weights).sum() * loc_weight
    width = preds["hm"].shape[-1]
    pred_boxes = boxes_at_cells(codes[mask], index[mask], width, point_cloud_range, cell)
    gt_boxes = targets.boxes[mask]
    if "iou" in preds:
        iou_pred = gather_cells(preds["iou"], index)[..., 0][mask]
        with torch.no_grad():
            iou_target = 2 * paired_iou_3d(pred_boxes.detach(), gt_boxes) - 1
        parts["iou"] = F.l1_loss(iou_pred, iou_target, reduction="sum") / num
    if iou_reg_loss:
        parts["iou_reg"] = (1 - axis_aligned_diou(pred_boxes, gt_boxes)).sum() / num * loc_weight
    return sum(parts.values()), parts


@torch.no_grad()
def decode_center(preds: dict[str, Tensor], *, point_cloud_range: tuple[float, ...], cell: tuple[float, float],
                  max_objects: int, score_thresh: float, post_center_limit_range: tuple[float, ...],
                  iou_rectifier: Tensor | None, nms_thresh: float, nms_pre_max: int,
                  nms_post_max: int) -> list[dict[str, Tensor]]:
    """Maps -> per frame {"boxes": (D, 7) radar frame, "scores": (D,), "labels": (D,) 0..K-1}.

    Top `max_objects` cells per class, then over the classes; keep centres inside `post_center_limit_range`
    with score > `score_thresh`; with `iou_rectifier` r the score becomes score^(1 - r) iou^r (iou from the
    "iou" map); then class-agnostic rotated NMS of the top `nms_pre_max`, at most `nms_post_max` kept.
    """
    heat = torch.sigmoid(preds["hm"].float())
    b, k, h, w = heat.shape
    top = min(max_objects, h * w)
    per_class_scores, per_class_cells = torch.topk(heat.reshape(b, k, -1), top)
    scores, which = torch.topk(per_class_scores.reshape(b, -1), top)
    labels = torch.div(which, top, rounding_mode="floor")
    cells = per_class_cells.reshape(b, -1).gather(1, which)
    codes = gather_cells(torch.cat([preds[m].float() for m in REGRESSION_MAPS], dim=1), cells)
    boxes = boxes_at_cells(codes, cells, w, point_cloud_range, cell)
    limit = boxes.new_tensor(post_center_limit_range)
    keep = (boxes[..., :3] >= limit[:3]).all(-1) & (boxes[..., :3] <= limit[3:]).all(-1) & (scores > score_thresh)
    if iou_rectifier is not None:
        iou = ((gather_cells(preds["iou"].float(), cells)[..., 0] + 1) / 2).clamp(0, 1)
        r = iou_rectifier.to(scores)[labels]
        scores = scores.pow(1 - r) * iou.pow(r)
    out = []
    for i in range(b):
        bx, sc, lb = boxes[i][keep[i]], scores[i][keep[i]], labels[i][keep[i]]
        pre = torch.topk(sc, min(nms_pre_max, sc.numel())).indices
        kept = pre[rotated_nms(bx[pre], sc[pre], nms_thresh, max_keep=nms_post_max)]
        out.append({"boxes": bx[kept], "scores": sc[kept], "labels": lb[kept].long()})
    return out
