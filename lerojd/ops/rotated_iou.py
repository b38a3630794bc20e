"""Rotated bird's-eye-view overlap of boxes, computed as KITTI's / VoD's `rotate_iou` does, vectorised.

A BEV box is a row (cx, cy, l, w, angle) in m and rad. The corners are the local corners
(-l/2, -w/2), (-l/2, w/2), (l/2, w/2), (l/2, -w/2) rotated by [[cos, sin], [-sin, cos]] (clockwise
for a positive angle in an x-right, y-up plane) and shifted by the centre; this is
`rbbox_to_corners` of `vod/evaluation/rotate_iou_cpu.py` (docs/evaluation.md, section 4).

Angle convention. The kernel turns corners clockwise (x right, y up), KITTI's convention for the
camera-frame rows (x, z, l, w, ry) the evaluator passes: there the length axis follows the object's
heading (cos ry, -sin ry) in the (x, z) plane, so the kernel sees every box's true footprint.
For overlap only a consistent convention on both sides matters: a global mirror image of all boxes,
(x, -y, l, w, -angle), gives the same IoU (tested). A sensor-frame box (x, y, l, w, yaw) with a
counter-clockwise yaw (radar, lidar: x forward, y left) must go in as (x, y, l, w, -yaw) -- or,
equivalently, mirrored as (x, -y, l, w, yaw); `bev_from_sensor_boxes` does it. Passing its yaw
unchanged would reflect each box about its own centre line, which is no global mirror: wrong IoUs
for any rotated pair.

Degenerate pairs. KITTI's algorithm fails on coincident boxes: two identical rotated boxes find only
some of their corners "inside" each other and get an overlap of about 0 (flipped headings can even
give IoU > 1). The evaluator therefore adds 0.01 rad to every detection (as the devkit does) and the
default mode reproduces the failure bit for bit. `robust=True`, for NMS, widens the inside test by
ROBUST_EPS and ignores near-parallel edge crossings, so that identical boxes give IoU 1; it agrees
with the default to ~1e-5 elsewhere.

Arithmetic (what makes the numbers the devkit's, docs/evaluation.md, section 4): the boxes are cast to float32; the
intersection polygon is found in float32 from the corners of each box inside the other (an inclusive
projection test) and the 16 edge-edge intersections (strict orientation tests), in the devkit's
candidate order; its vertices are sorted by the devkit's pseudo-angle around their mean (a stable
sort, as its insertion sort) and its area is a float64 sum of float32 fan-triangle areas. IoU is
inter / (float32(area_a + area_b) - inter) in float64, rounded to float32. One known difference:
the devkit's numba code takes cos/sin from glibc's `cosf`/`sinf`, which are not correctly rounded;
by default (`trig="float64"`, any device) they are float32(cos(float64)), which differs from glibc
by one ulp for ~1 % of angles, so overlaps can differ from the devkit's in the 7th significant digit.
`trig="libm"` calls the C library's `cosf`/`sinf` per box (ctypes, on the host: ~0.5 us a box), the
very functions numba calls, and then every overlap is bit-identical to the devkit's (the evaluator
uses it; the tests check both). Where the C library cannot be loaded, "libm" warns (RuntimeWarning)
and falls back to the float64 trig.

Nothing loops over pairs: pairs are processed as tensors, in chunks of `chunk_pairs`, on the input's
device (CPU or CUDA). Dense (N, M) calls first drop pairs whose circumscribed circles are apart
(their overlap is exactly 0 in the devkit's algorithm too), so sparse scenes cost little.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import warnings

import numpy as np
import torch
from torch import Tensor

CHUNK_PAIRS = 1 << 16  # pairs per polygon-clipping batch (peak memory ~100 MB)
ROBUST_EPS = 1e-5  # robust mode: relative slack of the inside test, and the near-parallel edge cut-off
_PREFILTER_ELEMS = 1 << 22  # (rows x M) bools per chunk of the circumscribed-circle test

__all__ = [
    "bev_corners",
    "bev_from_sensor_boxes",
    "candidate_pairs",
    "iou_from_intersection",
    "quad_intersection_area",
    "rotated_intersection_bev",
    "rotated_intersection_bev_aligned",
    "rotated_iou_bev",
    "rotated_iou_bev_aligned",
]


def _as_boxes(boxes: Tensor, name: str) -> Tensor:
    boxes = torch.as_tensor(boxes)
    if boxes.ndim != 2 or boxes.shape[1] != 5:
        raise ValueError(f"{name}: expected BEV boxes of shape (N, 5), got {tuple(boxes.shape)}")
    return boxes.to(torch.float32)


@functools.cache
def _libm() -> tuple | None:
    """The C library's float32 `cosf` and `sinf` (what numba's math.cos/sin on float32 call), or None."""
    try:
        lib = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
        fns = lib.cosf, lib.sinf
    except (OSError, AttributeError):
        return None
    for fn in fns:
        fn.restype, fn.argtypes = ctypes.c_float, [ctypes.c_float]
    return fns


def _cos_sin(angle: Tensor, trig: str) -> tuple[Tensor, Tensor]:
    """float32 cos and sin of float32 angles (N,); `trig` picks "float64" or "libm" (module docstring)."""
    if trig == "libm" and _libm() is not None:
        cosf, sinf = _libm()
        values = angle.detach().cpu().tolist()
        cos = np.array(list(map(cosf, values)), dtype=np.float32)
        sin = np.array(list(map(sinf, values)), dtype=np.float32)
        return torch.from_numpy(cos).to(angle.device), torch.from_numpy(sin).to(angle.device)
    if trig not in ("float64", "libm"):
        raise ValueError(f"trig must be 'float64' or 'libm', got {trig!r}")
    if trig == "libm":  # asked for the devkit's trig, but the C library's cosf / sinf could not be loaded
        warnings.warn("rotated_iou: the C library's cosf/sinf are unavailable; using float64 trig, so overlaps "
                      "may differ from the VoD devkit's in the 7th significant digit", RuntimeWarning, stacklevel=3)
    angle = angle.to(torch.float64)
    return torch.cos(angle).to(torch.float32), torch.sin(angle).to(torch.float32)


def bev_corners(boxes: Tensor, trig: str = "float64") -> Tensor:
    """BEV boxes (N, 5) (cx, cy, l, w, angle) -> float32 corners (N, 4, 2), the devkit's corner order."""
    boxes = _as_boxes(boxes, "boxes")
    cos, sin = _cos_sin(boxes[:, 4], trig)
    cos, sin = cos[:, None], sin[:, None]
    half_l, half_w = boxes[:, 2:3] / 2, boxes[:, 3:4] / 2
    local_x = torch.cat([-half_l, -half_l, half_l, half_l], dim=1)  # (N, 4)
    local_y = torch.cat([-half_w, half_w, half_w, -half_w], dim=1)
    x = cos * local_x + sin * local_y + boxes[:, 0:1]
    y = -sin * local_x + cos * local_y + boxes[:, 1:2]
    return torch.stack([x, y], dim=-1)


# The kernels below work on "struct of arrays" corners: x and y of shape (4, P), pairs along the last,
# contiguous axis, so that every elementwise op runs on contiguous memory.


def _inside(px: Tensor, py: Tensor, qx: Tensor, qy: Tensor, robust: bool = False) -> Tensor:
    """Bool (4, P): point k of (px, py) inside quadrilateral (qx, qy), the devkit's inclusive test.

    `robust` widens the test by ROBUST_EPS of the edge length (a corner on the other box's edge).
    """
    ab0, ab1 = qx[1] - qx[0], qy[1] - qy[0]
    ad0, ad1 = qx[3] - qx[0], qy[3] - qy[0]
    ap0, ap1 = px - qx[0], py - qy[0]
    abab = ab0 * ab0 + ab1 * ab1
    abap = ab0 * ap0 + ab1 * ap1
    adad = ad0 * ad0 + ad1 * ad1
    adap = ad0 * ap0 + ad1 * ap1
    if robust:
        tol_ab, tol_ad = ROBUST_EPS * abab, ROBUST_EPS * adad
        return (abab + tol_ab >= abap) & (abap >= -tol_ab) & (adad + tol_ad >= adap) & (adap >= -tol_ad)
    return (abab >= abap) & (abap >= 0) & (adad >= adap) & (adap >= 0)


def _edge_intersections(ax: Tensor, ay: Tensor, bx: Tensor, by: Tensor,
                        robust: bool = False) -> tuple[Tensor, Tensor, Tensor]:
    """x, y (16, P) and validity (16, P) of edge i of a with edge j of b, in the devkit's i-major order.

    `robust` drops near-parallel edge pairs (|sin| <= ROBUST_EPS), whose float32 "crossing" is noise.
    """
    nxt = [1, 2, 3, 0]
    A0, A1 = ax[:, None], ay[:, None]  # (4, 1, P): edge i of a runs A -> B
    B0, B1 = ax[nxt, None], ay[nxt, None]
    C0, C1 = bx[None], by[None]  # (1, 4, P): edge j of b runs C -> D
    D0, D1 = bx[None, nxt], by[None, nxt]
    BA0, BA1 = B0 - A0, B1 - A1
    DA0, CA0 = D0 - A0, C0 - A0
    DA1, CA1 = D1 - A1, C1 - A1
    acd = DA1 * CA0 > CA1 * DA0
    bcd = (D1 - B1) * (C0 - B0) > (C1 - B1) * (D0 - B0)
    abc = CA1 * BA0 > BA1 * CA0
    abd = DA1 * BA0 > BA1 * DA0
    valid = (acd != bcd) & (abc != abd)
    DC0, DC1 = D0 - C0, D1 - C1
    ABBA = A0 * B1 - B0 * A1
    CDDC = C0 * D1 - D0 * C1
    DH = BA1 * DC0 - BA0 * DC1
    Dx = ABBA * DC0 - BA0 * CDDC
    Dy = ABBA * DC1 - BA1 * CDDC
    if robust:
        valid = valid & (DH * DH > ROBUST_EPS**2 * (BA0 * BA0 + BA1 * BA1) * (DC0 * DC0 + DC1 * DC1))
    P = ax.shape[-1]
    # garbage (inf, nan) where not valid: masked by the caller
    return (Dx / DH).reshape(16, P), (Dy / DH).reshape(16, P), valid.reshape(16, P)


def _polygon_area(ax: Tensor, ay: Tensor, bx: Tensor, by: Tensor, robust: bool = False) -> Tensor:
    """Intersection area (P,) float64 of quadrilaterals a, b given as float32 x, y (4, P), the devkit's way.

    `robust` (see the module docstring) makes coincident corners and collinear edges count once.
    """
    P = ax.shape[-1]
    # 1. candidate vertices in the devkit's order: corner i of a if inside b, corner i of b if inside a
    #    (i = 0..3), then the 16 edge intersections
    corner_x = torch.stack([ax, bx], dim=1).reshape(8, P)
    corner_y = torch.stack([ay, by], dim=1).reshape(8, P)
    inside_a, inside_b = _inside(ax, ay, bx, by, robust), _inside(bx, by, ax, ay, robust)
    corner_ok = torch.stack([inside_a, inside_b], dim=1).reshape(8, P)
    edge_x, edge_y, edge_ok = _edge_intersections(ax, ay, bx, by, robust)
    ok = torch.cat([corner_ok, edge_ok])  # (24, P)
    zero = ax.new_zeros(())
    px = torch.where(ok, torch.cat([corner_x, edge_x]), zero)
    py = torch.where(ok, torch.cat([corner_y, edge_y]), zero)
    n = ok.sum(dim=0)
    # 2. their mean: summed in candidate order in float32 (adding the masked zeros changes nothing),
    #    divided in float64 and rounded, as numba's float32 / int32 does
    sx, sy = px[0], py[0]
    for s in range(1, px.shape[0]):
        sx, sy = sx + px[s], sy + py[s]
    count = n.clamp(min=1).to(torch.float64)
    cx = (sx.to(torch.float64) / count).to(torch.float32)
    cy = (sy.to(torch.float64) / count).to(torch.float32)
    # 3. pseudo-angle key: v / |v| -> v_x, mapped to -2 - v_x below the centre; stable sort (the
    #    devkit's insertion sort keeps candidate order on ties), invalid candidates last
    vx, vy = px - cx, py - cy
    d = torch.sqrt(vx * vx + vy * vy)
    nonzero = d != 0
    vx = torch.where(nonzero, vx / d, vx)
    vy = torch.where(nonzero, vy / d, vy)
    key = torch.where(vy < 0, -2 - vx, vx)
    key = torch.where(ok, key, torch.full_like(key, float("inf")))
    order = torch.sort(key.T, dim=1, stable=True).indices  # (P, 24)
    px = torch.gather(px.T, 1, order).T.contiguous()
    py = torch.gather(py.T, 1, order).T.contiguous()
    # 4. fan of triangles from the first vertex: float32 cross products, float64 halves and sum
    area = torch.zeros(P, dtype=torch.float64, device=ax.device)
    a0, a1 = px[0], py[0]
    n_max = int(n.max()) if P else 0
    for k in range(max(n_max - 2, 0)):
        b0, b1, c0, c1 = px[k + 1], py[k + 1], px[k + 2], py[k + 2]
        cross = (a0 - c0) * (b1 - c1) - (a1 - c1) * (b0 - c0)
        tri = (cross.to(torch.float64) / 2.0).abs()
        area = area + torch.where(k < n - 2, tri, torch.zeros_like(tri))
    return area


def _soa(corners: Tensor) -> tuple[Tensor, Tensor]:
    """Corners (P, 4, 2) -> contiguous x, y (4, P)."""
    return corners[..., 0].T.contiguous(), corners[..., 1].T.contiguous()


def quad_intersection_area(ca: Tensor, cb: Tensor, *, robust: bool = False,
                           chunk_pairs: int = CHUNK_PAIRS) -> Tensor:
    """Intersection area (P,) float64 of corner sets `ca`, `cb` (P, 4, 2) from `bev_corners`, in chunks.

    The float64 value the devkit accumulates before storing it; float32 of it is its criterion-2 overlap.
    """
    out = torch.zeros(ca.shape[0], dtype=torch.float64, device=ca.device)
    for start in range(0, ca.shape[0], chunk_pairs):
        sl = slice(start, start + chunk_pairs)
        out[sl] = _polygon_area(*_soa(ca[sl]), *_soa(cb[sl]), robust=robust)
    return out


def iou_from_intersection(a: Tensor, b: Tensor, inter: Tensor) -> Tensor:
    """IoU (P,) float32 of pairs a[i], b[i] (P, 5) given their float64 intersection area (P,).

    float32(inter / (float32(area_a + area_b) - inter)) as the devkit; 0 where the union is not positive.
    """
    a, b = _as_boxes(a, "a"), _as_boxes(b, "b")
    union = (a[:, 2] * a[:, 3] + b[:, 2] * b[:, 3]).to(torch.float64) - inter
    safe = torch.where(union > 0, union, torch.ones_like(union))
    return torch.where(union > 0, inter / safe, torch.zeros_like(inter)).to(torch.float32)


def rotated_intersection_bev_aligned(a: Tensor, b: Tensor, *, robust: bool = False, trig: str = "float64",
                                     chunk_pairs: int = CHUNK_PAIRS) -> Tensor:
    """Intersection area (P,) float64 of box pairs a[i], b[i] (P, 5); a[i] is the devkit's rbox1."""
    a, b = _as_boxes(a, "a"), _as_boxes(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"aligned pairs need equal shapes, got {tuple(a.shape)} and {tuple(b.shape)}")
    return quad_intersection_area(bev_corners(a, trig), bev_corners(b, trig), robust=robust,
                                  chunk_pairs=chunk_pairs)


def rotated_iou_bev_aligned(a: Tensor, b: Tensor, *, robust: bool = False, trig: str = "float64",
                            chunk_pairs: int = CHUNK_PAIRS) -> Tensor:
    """IoU (P,) float32 of box pairs a[i], b[i] (P, 5): the devkit's criterion -1 with rbox1 = a[i]."""
    inter = rotated_intersection_bev_aligned(a, b, robust=robust, trig=trig, chunk_pairs=chunk_pairs)
    iou = iou_from_intersection(a, b, inter)
    return iou.clamp(0.0, 1.0) if robust else iou


def candidate_pairs(a: Tensor, b: Tensor) -> tuple[Tensor, Tensor]:
    """Index pairs (i, j) of boxes a (N, 5), b (M, 5) whose circumscribed circles meet (with margin).

    Every other pair's overlap is exactly 0 in the devkit's algorithm (no corner inside, no edge
    crossing), so only these need the polygon clipping.
    """
    a, b = _as_boxes(a, "a"), _as_boxes(b, "b")
    radius_a = 0.5 * torch.sqrt(a[:, 2] * a[:, 2] + a[:, 3] * a[:, 3])
    radius_b = 0.5 * torch.sqrt(b[:, 2] * b[:, 2] + b[:, 3] * b[:, 3])
    rows = max(1, _PREFILTER_ELEMS // max(b.shape[0], 1))
    idx_i, idx_j = [], []
    for start in range(0, a.shape[0], rows):
        sl = slice(start, start + rows)
        dist2 = (a[sl, None, 0] - b[None, :, 0]) ** 2 + (a[sl, None, 1] - b[None, :, 1]) ** 2
        reach = (radius_a[sl, None] + radius_b[None, :]) * 1.001 + 1e-4  # generous: float32 rounding
        i, j = torch.nonzero(dist2 <= reach * reach, as_tuple=True)
        idx_i.append(i + start)
        idx_j.append(j)
    if not idx_i:
        empty = torch.zeros(0, dtype=torch.long, device=a.device)
        return empty, empty
    return torch.cat(idx_i), torch.cat(idx_j)


def _dense(a: Tensor, b: Tensor, robust: bool, trig: str, chunk_pairs: int, iou: bool) -> Tensor:
    a, b = _as_boxes(a, "a"), _as_boxes(b, "b")
    out = torch.zeros(a.shape[0], b.shape[0], dtype=torch.float32, device=a.device)
    i, j = candidate_pairs(a, b)
    if not i.numel():
        return out
    ca, cb = bev_corners(a, trig), bev_corners(b, trig)  # once per box, gathered per pair below
    for start in range(0, i.numel(), chunk_pairs):
        ic, jc = i[start:start + chunk_pairs], j[start:start + chunk_pairs]
        inter = _polygon_area(*_soa(ca[ic]), *_soa(cb[jc]), robust=robust)
        if iou:
            value = iou_from_intersection(a[ic], b[jc], inter)
            out[ic, jc] = value.clamp(0.0, 1.0) if robust else value
        else:
            out[ic, jc] = inter.to(torch.float32)
    return out


def rotated_intersection_bev(a: Tensor, b: Tensor, *, robust: bool = False, trig: str = "float64",
                             chunk_pairs: int = CHUNK_PAIRS) -> Tensor:
    """Intersection area (N, M) float32 of BEV boxes a (N, 5) and b (M, 5) (cx, cy, l, w, angle).

    Entry (i, j) is the devkit's `rotate_iou_eval(b, a, criterion=2)[j, i]` (a[i] is its rbox1).
    """
    return _dense(a, b, robust, trig, chunk_pairs, iou=False)


def rotated_iou_bev(a: Tensor, b: Tensor, *, robust: bool = False, trig: str = "float64",
                    chunk_pairs: int = CHUNK_PAIRS) -> Tensor:
    """IoU (N, M) float32 of BEV boxes a (N, 5) and b (M, 5) (cx, cy, l, w, angle, module docstring).

    Default: the devkit's `rotate_iou_eval(b, a)[j, i]` (a[i] is its rbox1), bit for bit with
    trig="libm", including its failure on coincident boxes. `robust=True` (for NMS) gives ~1 for
    identical boxes. 0 for pairs that do not touch and for zero-area pairs; on the inputs' device.
    """
    return _dense(a, b, robust, trig, chunk_pairs, iou=True)


def bev_from_sensor_boxes(boxes: Tensor) -> Tensor:
    """Sensor-frame boxes (N, 7) (x, y, z, l, w, h, yaw), yaw counter-clockwise -> kernel rows (N, 5).

    (x, y, l, w, -yaw): the kernel turns corners clockwise, so the yaw is negated to keep each box's
    true footprint (passing yaw itself would reflect every box about its own centre line).
    """
    boxes = torch.as_tensor(boxes)
    return torch.stack([boxes[:, 0], boxes[:, 1], boxes[:, 3], boxes[:, 4], -boxes[:, 6]], dim=1)
