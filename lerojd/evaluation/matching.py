"""KITTI/VoD matching and AP, vectorised: the devkit's `clean_data`, `compute_statistics_jit`,
`get_thresholds` and `get_m_ap` (docs/evaluation.md, sections 2, 5 and 6).

The devkit walks the ground truth of each frame in file order and lets every box take one free
detection (greedy). Frames do not interact, so here step r handles the r-th ground-truth box (among
those with any candidate detection) of every frame at once, and the PR pass runs all score
thresholds at once: arrays (thresholds, boxes, candidates), no loop over frames or pairs.
"""

from __future__ import annotations

import numpy as np

from lerojd.evaluation.overlaps import FlatBoxes
from lerojd.evaluation.protocol import Region

N_SAMPLE_PTS = 41  # points of the PR curve (the devkit's N_SAMPLE_PTS)
NO_DETECTION = -10000000.0  # the devkit's initial "valid_detection" score: a det must score above it
NEIGHBOURS = {"car": "van", "pedestrian": "person_sitting"}  # KITTI's neighbour classes (inactive on VoD)


def gt_ignore_flags(gt: FlatBoxes, cls: str, region: Region, min_height: float, max_occlusion: float) -> np.ndarray:
    """Per ground-truth box: 0 counted, 1 ignored (neither counted nor missed), -1 not this class.

    Ignored: a box of the class with occlusion > max_occlusion, 2D height <= min_height, or centre
    outside the region; boxes of a neighbour class are always 1.
    """
    cls = cls.lower()
    same = gt.name == cls
    neighbour = gt.name == NEIGHBOURS.get(cls, None)
    ignore = (gt.occluded > max_occlusion) | (gt.height <= min_height) | ~region.contains(gt.loc)
    flags = np.full(len(gt), -1, dtype=np.int8)
    flags[same & ignore | neighbour] = 1
    flags[same & ~ignore] = 0
    return flags


def dt_ignore_flags(dt: FlatBoxes, cls: str, region: Region, min_height: float) -> np.ndarray:
    """Per detection: 1 if its 2D height < min_height or its centre is outside the region (any class),
    else 0 if it is of the class, else -1 (the devkit's order of tests)."""
    flags = np.where(dt.name == cls.lower(), 0, -1).astype(np.int8)
    flags[(dt.height < min_height) | ~region.contains(dt.loc)] = 1
    return flags


class Candidates:
    """Per ground-truth box with at least one candidate detection: the candidates, padded.

    A candidate is a detection of the same frame with overlap > min_overlap (strict) whose flag is not
    -1, for a box whose flag is not -1. rows (B,) flat gt index; det, overlap, mask (B, K) in detection
    file order; rank (B,) the box's position among such boxes of its frame.
    """

    def __init__(self, gt_idx, dt_idx, overlap, min_overlap, gt_flags, dt_flags, gt_frame):
        keep = (overlap > min_overlap) & (gt_flags[gt_idx] != -1) & (dt_flags[dt_idx] != -1)
        g, d, ov = gt_idx[keep], dt_idx[keep], overlap[keep]  # sorted by g, then d
        self.rows, first, count = np.unique(g, return_index=True, return_counts=True)
        width = int(count.max()) if len(count) else 0
        group = np.repeat(np.arange(len(self.rows)), count)
        slot = np.arange(len(g)) - np.repeat(first, count)
        self.det = np.zeros((len(self.rows), width), dtype=np.int64)
        self.overlap = np.full((len(self.rows), width), -np.inf)
        self.mask = np.zeros((len(self.rows), width), dtype=bool)
        self.det[group, slot], self.overlap[group, slot], self.mask[group, slot] = d, ov, True
        frame = gt_frame[self.rows]  # non-decreasing, as the rows
        self.rank = np.arange(len(self.rows)) - np.searchsorted(frame, frame, side="left")
        order = np.argsort(self.rank, kind="stable")
        bounds = np.searchsorted(self.rank[order], np.arange(self.rank.max() + 2 if len(order) else 1))
        self.steps = [order[bounds[r]:bounds[r + 1]] for r in range(len(bounds) - 1)]


def tp_scores(cand: Candidates, gt_flags, dt_flags, scores, n_dt: int) -> np.ndarray:
    """Scores of the true positives of the threshold pass (`compute_fp=False`).

    Each box takes its highest-scoring free candidate (first in file order on ties); it is a true
    positive when both the box and the detection have flag 0.
    """
    assigned = np.zeros(n_dt, dtype=bool)
    out = []
    for sel in cand.steps:
        det = cand.det[sel]
        free = cand.mask[sel] & ~assigned[det]
        s = np.where(free, scores[det], -np.inf)
        pick = s.argmax(axis=1)
        best = s[np.arange(len(sel)), pick]
        has = free.any(axis=1) & (best > NO_DETECTION)
        chosen = det[np.arange(len(sel)), pick][has]
        assigned[chosen] = True
        tp = (gt_flags[cand.rows[sel][has]] == 0) & (dt_flags[chosen] == 0)
        out.append(scores[chosen[tp]])
    return np.concatenate(out) if out else np.zeros(0)


def get_thresholds(scores: np.ndarray, num_gt: int, num_sample_pts: int = N_SAMPLE_PTS) -> np.ndarray:
    """The devkit's score thresholds: walk the sorted TP scores, keep the one nearest each recall step."""
    scores = np.sort(np.asarray(scores, dtype=np.float64))[::-1]
    n = len(scores)
    if n == 0:
        return np.zeros(0)
    i = np.arange(n)
    l_recall = (i + 1) / num_gt
    r_recall = np.where(i < n - 1, (i + 2) / num_gt, l_recall)
    thresholds, current, start = [], 0.0, 0
    while start < n:
        skip = ((r_recall[start:] - current) < (current - l_recall[start:])) & (i[start:] < n - 1)
        j = start + int(np.argmax(~skip))  # the last score is never skipped
        thresholds.append(scores[j])
        current += 1 / (num_sample_pts - 1.0)
        start = j + 1
    return np.array(thresholds)


def pr_counts(cand: Candidates, thresholds, gt_flags, dt_flags, scores, n_dt: int) -> tuple:
    """tp, fp, fn (T,) of the PR pass (`compute_fp=True`) at every threshold at once.

    Detections scoring below the threshold are skipped. Each box takes the free candidate with flag 0
    of largest overlap (first on ties), else the first free candidate with flag 1; a match with a
    flag-1 box or detection counts as neither TP nor FP; unmatched flag-0 boxes are FN; unmatched
    flag-0 detections above the threshold are FP.
    """
    T = len(thresholds)
    assigned = np.zeros((T, n_dt), dtype=bool)
    tp = np.zeros(T, dtype=np.int64)
    matched_gt = np.zeros(T, dtype=np.int64)
    thr = np.asarray(thresholds, dtype=np.float64)[:, None, None]
    for sel in cand.steps:
        det = cand.det[sel]  # (B, K)
        free = cand.mask[sel][None] & ~assigned[:, det] & (scores[det][None] >= thr)  # (T, B, K)
        flag = dt_flags[det][None]
        valid = free & (flag == 0)
        best = np.where(valid, cand.overlap[sel][None], -np.inf).argmax(axis=2)
        has_valid = valid.any(axis=2)
        ignored = free & (flag == 1)
        first_ignored = ignored.argmax(axis=2)
        has = has_valid | ignored.any(axis=2)
        slot = np.where(has_valid, best, first_ignored)  # (T, B)
        chosen = det[np.arange(len(sel))[None], slot]
        ti, bi = np.nonzero(has)
        assigned[ti, chosen[ti, bi]] = True
        counted = gt_flags[cand.rows[sel]][None] == 0
        tp += (has_valid & counted).sum(axis=1)
        matched_gt += (has & counted).sum(axis=1)
    num_valid_gt = int((gt_flags == 0).sum())
    fn = num_valid_gt - matched_gt
    open_dt = (dt_flags == 0)[None] & (scores[None] >= thr[:, :, 0]) & ~assigned
    fp = open_dt.sum(axis=1)
    return tp, fp, fn


def average_precision(tp, fp, recall_points: int = 11) -> float:
    """AP in percent from the counts at the (<= 41) thresholds: suffix-max precision, sampled as the devkit.

    11 points: precision at indices 0, 4, ..., 40 (recall 0 included) / 11; 40 points: indices 1..40.
    """
    precision = np.zeros(N_SAMPLE_PTS)
    with np.errstate(divide="ignore", invalid="ignore"):
        precision[:len(tp)] = np.asarray(tp, np.float64) / (np.asarray(tp, np.float64) + fp)
    precision = np.maximum.accumulate(precision[::-1])[::-1]  # precision[i] = max(precision[i:])
    if recall_points == 11:
        points, divisor = range(0, N_SAMPLE_PTS, 4), 11
    elif recall_points == 40:
        points, divisor = range(1, N_SAMPLE_PTS), 40
    else:
        raise ValueError(f"recall_points must be 11 or 40, got {recall_points}")
    total = 0.0
    for i in points:  # the devkit's sequential float64 sum
        total = total + precision[i]
    return float(total / divisor * 100)


def class_ap(gt: FlatBoxes, dt: FlatBoxes, gt_idx, dt_idx, overlap, min_overlap: float,
             gt_flags, dt_flags, recall_points: int) -> float:
    """AP (percent) of one class, region and metric from the pair overlaps and the ignore flags."""
    cand = Candidates(gt_idx, dt_idx, overlap, min_overlap, gt_flags, dt_flags, gt.frame)
    num_valid_gt = int((gt_flags == 0).sum())
    scores = tp_scores(cand, gt_flags, dt_flags, dt.score, len(dt))
    thresholds = get_thresholds(scores, num_valid_gt)
    if len(thresholds) == 0:
        return 0.0
    tp, fp, _ = pr_counts(cand, thresholds, gt_flags, dt_flags, dt.score, len(dt))
    return average_precision(tp, fp, recall_points)
