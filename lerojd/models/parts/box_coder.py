"""ResidualCoder (OpenPCDet; docs/pointpillars.md, section 2.3): two pure, mutually inverse functions.

With d = sqrt(l_a^2 + w_a^2): dx = (x_g - x_a) / d, dy = (y_g - y_a) / d, dz = (z_g - z_a) / h_a,
dl = log(l_g / l_a), dw = log(w_g / w_a), dh = log(h_g / h_a), dyaw = yaw_g - yaw_a.
Boxes (..., 7) = (x, y, z centre, l, w, h, yaw), m and rad, any sensor frame.
"""

from __future__ import annotations

import torch
from torch import Tensor

_MIN_SIZE = 1e-5  # sizes are clamped before taking logs (OpenPCDet)


def encode_boxes(boxes: Tensor, anchors: Tensor) -> Tensor:
    """Ground-truth boxes (..., 7) relative to anchors (..., 7) -> regression targets (..., 7)."""
    xa, ya, za, la, wa, ha, ra = torch.unbind(anchors, dim=-1)
    xg, yg, zg, lg, wg, hg, rg = torch.unbind(boxes, dim=-1)
    la, wa, ha = la.clamp(min=_MIN_SIZE), wa.clamp(min=_MIN_SIZE), ha.clamp(min=_MIN_SIZE)
    lg, wg, hg = lg.clamp(min=_MIN_SIZE), wg.clamp(min=_MIN_SIZE), hg.clamp(min=_MIN_SIZE)
    diag = torch.sqrt(la ** 2 + wa ** 2)
    return torch.stack([(xg - xa) / diag, (yg - ya) / diag, (zg - za) / ha,
                        torch.log(lg / la), torch.log(wg / wa), torch.log(hg / ha), rg - ra], dim=-1)


def decode_boxes(deltas: Tensor, anchors: Tensor) -> Tensor:
    """Regression outputs (..., 7) relative to anchors (..., 7) -> boxes (..., 7); inverse of `encode_boxes`."""
    xa, ya, za, la, wa, ha, ra = torch.unbind(anchors, dim=-1)
    dx, dy, dz, dl, dw, dh, dr = torch.unbind(deltas, dim=-1)
    la, wa, ha = la.clamp(min=_MIN_SIZE), wa.clamp(min=_MIN_SIZE), ha.clamp(min=_MIN_SIZE)
    diag = torch.sqrt(la ** 2 + wa ** 2)
    return torch.stack([dx * diag + xa, dy * diag + ya, dz * ha + za,
                        torch.exp(dl) * la, torch.exp(dw) * wa, torch.exp(dh) * ha, dr + ra], dim=-1)
