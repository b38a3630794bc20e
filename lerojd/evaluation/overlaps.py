"""Ground truth and detections of many frames as flat arrays, and their BEV / 3D overlaps per frame.

Overlaps follow the devkit's `calculate_iou_partly` (docs/evaluation.md, section 4) in the
camera frame: BEV boxes (x, z, l, w, ry) with 0.01 rad added to every *detection's* ry (the devkit
adds it to its first argument, which `eval_class` makes the detections: it keeps KITTI's polygon
clipping away from coincident boxes); the ground-truth box is the kernel's first box. BEV IoU is the
float32 IoU of `lerojd.ops.rotated_iou`; 3D IoU multiplies the float32 BEV intersection area by the
overlap along camera y (down, `location` at the bottom) in float64 over the union volume, stored as
float32 -- as `d3_box_overlap_kernel` writes into its float32 array.

Only pairs within one frame are formed, and only those whose BEV circumscribed circles meet are
clipped (every other pair overlaps exactly 0 in the devkit too).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, fields

import numpy as np
import torch

from lerojd.data.vod import Labels
from lerojd.ops.rotated_iou import bev_corners, iou_from_intersection, quad_intersection_area
from lerojd.runtime.threads import one_torch_thread

DT_ROTATION_OFFSET = 0.01  # rad, added to detections' ry for BEV and 3D overlap (devkit quirk, kept)


@dataclass
class FlatBoxes:
    """The boxes of many frames, concatenated in frame order; frame f owns rows start[f]:start[f+1].

    name: lower-cased class names (the devkit compares lower-case); height: 2D box height in px
    (bottom - top; absolute for detections, as the devkit); loc (n, 3) bottom centre, dims_lhw
    (n, 3) l h w, ry (n,): camera frame; score (n,) (NaN for ground truth).
    """

    start: np.ndarray
    name: np.ndarray
    occluded: np.ndarray
    height: np.ndarray
    loc: np.ndarray
    dims_lhw: np.ndarray
    ry: np.ndarray
    score: np.ndarray

    def __len__(self) -> int:
        return len(self.name)

    @property
    def frame(self) -> np.ndarray:
        """Frame index (n,) of every row."""
        return np.repeat(np.arange(len(self.start) - 1), np.diff(self.start))


def flatten(frames: Sequence[Labels], detections: bool) -> FlatBoxes:
    """Concatenate per-frame Labels (camera frame, file order kept) into FlatBoxes."""
    counts = np.array([len(lab) for lab in frames], dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(counts)])

    def cat(field: str, shape: tuple, dtype) -> np.ndarray:
        parts = [np.asarray(getattr(lab, field), dtype=dtype).reshape(-1, *shape) for lab in frames]
        return np.concatenate(parts) if parts else np.zeros((0, *shape), dtype=dtype)

    bbox = cat("bbox", (4,), np.float64)
    height = bbox[:, 3] - bbox[:, 1]
    names = cat("name", (), object)
    return FlatBoxes(
        start=start,
        name=np.array([str(n).lower() for n in names], dtype=object),
        occluded=cat("occluded", (), np.float64),
        height=np.abs(height) if detections else height,
        loc=cat("loc", (3,), np.float64),
        dims_lhw=cat("dims_hwl", (3,), np.float64)[:, [2, 0, 1]],
        ry=cat("ry", (), np.float64),
        score=cat("score", (), np.float64) if detections else np.full(len(names), np.nan),
    )


def _frame_rows(start: np.ndarray, picks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, new start): the rows of frames `picks` in that order (frame f owns start[f]:start[f+1])
    and where each picked frame starts among them."""
    counts = np.diff(start)[picks]
    new_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    rows = np.repeat(start[picks] - new_start[:-1], counts) + np.arange(new_start[-1])
    return rows, new_start


def take_frames(boxes: FlatBoxes, picks: np.ndarray) -> FlatBoxes:
    """The boxes of frames `picks` (indices, repeats allowed) in that order."""
    rows, start = _frame_rows(boxes.start, picks)
    return FlatBoxes(start=start, **{f.name: getattr(boxes, f.name)[rows] for f in fields(boxes) if f.name != "start"})


@dataclass
class PairOverlaps:
    """Overlaps of the (ground truth, detection) pairs of each frame that touch in BEV.

    gt, dt: flat row indices (P,), sorted by gt then dt; bev, d3: float32 IoU values as float64 (P,).
    Pairs absent here overlap 0.
    """

    gt: np.ndarray
    dt: np.ndarray
    bev: np.ndarray
    d3: np.ndarray


def _frame_pairs(gt: FlatBoxes, dt: FlatBoxes, gt_rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All (gt row, dt row) pairs within each frame for `gt_rows` (ascending), gt-major, each gt's
    detections in file order."""
    gt_frame = gt.frame[gt_rows]
    dt_start, dt_count = dt.start[:-1], np.diff(dt.start)
    per_gt = dt_count[gt_frame]
    total = int(per_gt.sum())
    g = np.repeat(gt_rows, per_gt)
    first_pair = np.cumsum(per_gt) - per_gt
    d = np.repeat(dt_start[gt_frame] - first_pair, per_gt) + np.arange(total)
    return g, d


def _bev_rows(boxes: FlatBoxes, ry_offset: float) -> np.ndarray:
    """(n, 5) float32 rows (x, z, l, w, ry + offset), cast as the devkit casts them."""
    ry = boxes.ry + ry_offset  # float64 addition, then float32, as `rotation_y + 0.01` and astype
    return np.column_stack([boxes.loc[:, 0], boxes.loc[:, 2], boxes.dims_lhw[:, 0], boxes.dims_lhw[:, 2],
                            ry]).astype(np.float32)


@contextlib.contextmanager
def _one_thread(device) -> Iterator[None]:
    """Run torch's CPU ops on one thread: the arrays are small, and on a busy machine (parallel
    Snakemake jobs) OpenMP threads waiting for each other made the kernel ~10x slower."""
    if torch.device(device).type != "cpu":
        yield
        return
    with one_torch_thread():
        yield


def pair_overlaps(gt: FlatBoxes, dt: FlatBoxes, trig: str = "libm", device: str | torch.device = "cpu",
                  chunk_pairs: int = 1 << 16, gt_mask: np.ndarray | None = None) -> PairOverlaps:
    """BEV and 3D IoU of every touching (gt, dt) pair of each frame, exactly as the devkit computes them.

    gt_mask (n_gt,) bool limits the pairs to those ground-truth boxes (the others' overlaps are then
    reported as 0: the evaluator passes the boxes of an evaluated or neighbour class, the only ones
    whose overlaps the matching reads).
    """
    rows = np.arange(len(gt)) if gt_mask is None else np.nonzero(gt_mask)[0]
    with _one_thread(device):
        return _pair_overlaps(gt, dt, rows, trig, device, chunk_pairs)


def _pair_overlaps(gt: FlatBoxes, dt: FlatBoxes, rows, trig: str, device, chunk_pairs: int) -> PairOverlaps:
    g, d = _frame_pairs(gt, dt, rows)
    gt_bev, dt_bev = _bev_rows(gt, 0.0), _bev_rows(dt, DT_ROTATION_OFFSET)
    # 1. circumscribed-circle test in float64 (generous margin): other pairs overlap exactly 0
    radius_g = 0.5 * np.hypot(gt_bev[:, 2], gt_bev[:, 3]).astype(np.float64)
    radius_d = 0.5 * np.hypot(dt_bev[:, 2], dt_bev[:, 3]).astype(np.float64)
    dx = gt_bev[g, 0].astype(np.float64) - dt_bev[d, 0]
    dz = gt_bev[g, 1].astype(np.float64) - dt_bev[d, 1]
    reach = (radius_g[g] + radius_d[d]) * 1.001 + 1e-4
    near = dx * dx + dz * dz <= reach * reach
    g, d = g[near], d[near]
    # 2. exact BEV intersection (float64 accumulation of float32 clipping), corners once per box
    gt_t, dt_t = torch.from_numpy(gt_bev).to(device), torch.from_numpy(dt_bev).to(device)
    corners_g, corners_d = bev_corners(gt_t, trig), bev_corners(dt_t, trig)
    gi, di = torch.from_numpy(g).to(device), torch.from_numpy(d).to(device)
    inter = torch.zeros(len(g), dtype=torch.float64, device=device)
    bev = torch.zeros(len(g), dtype=torch.float32, device=device)
    for s in range(0, len(g), chunk_pairs):
        gc, dc = gi[s:s + chunk_pairs], di[s:s + chunk_pairs]
        inter[s:s + chunk_pairs] = quad_intersection_area(corners_g[gc], corners_d[dc], chunk_pairs=chunk_pairs)
        bev[s:s + chunk_pairs] = iou_from_intersection(gt_t[gc], dt_t[dc], inter[s:s + chunk_pairs])
    r_inc = inter.to(torch.float32).cpu().numpy().astype(np.float64)  # the devkit's criterion-2 array
    # 3. 3D: overlap along camera y (pointing down; location is the bottom centre), float64
    gy, gh = gt.loc[g, 1], gt.dims_lhw[g, 1]
    dy, dh = dt.loc[d, 1], dt.dims_lhw[d, 1]
    iw = np.minimum(dy, gy) - np.maximum(dy - dh, gy - gh)
    vol_g = gt.dims_lhw[g, 0] * gt.dims_lhw[g, 1] * gt.dims_lhw[g, 2]
    vol_d = dt.dims_lhw[d, 0] * dt.dims_lhw[d, 1] * dt.dims_lhw[d, 2]
    inc = iw * r_inc
    ok = (r_inc > 0) & (iw > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        d3 = np.where(ok, inc / (vol_d + vol_g - inc), 0.0)
    return PairOverlaps(gt=g, dt=d, bev=bev.cpu().numpy().astype(np.float64),
                        d3=d3.astype(np.float32).astype(np.float64))


def take_pairs(pairs: PairOverlaps, gt: FlatBoxes, dt: FlatBoxes, taken_gt: FlatBoxes, taken_dt: FlatBoxes,
               picks: np.ndarray) -> PairOverlaps:
    """The pair overlaps of frames `picks` of (gt, dt), with row indices into taken_gt / taken_dt, which are
    `take_frames(gt, picks)` / `take_frames(dt, picks)`.

    The pairs of a frame are contiguous (sorted by gt row, and gt rows by frame), so the pairs of the
    picked frames keep the gt-then-dt order; a pair moves by its frame's shift of rows.
    """
    rows, new_pair_start = _frame_rows(np.searchsorted(pairs.gt, gt.start), picks)
    counts = np.diff(new_pair_start)

    def moved(index: np.ndarray, start: np.ndarray, taken_start: np.ndarray) -> np.ndarray:
        return index[rows] + np.repeat(taken_start[:-1] - start[picks], counts)

    return PairOverlaps(gt=moved(pairs.gt, gt.start, taken_gt.start), dt=moved(pairs.dt, dt.start, taken_dt.start),
                        bev=pairs.bev[rows], d3=pairs.d3[rows])
