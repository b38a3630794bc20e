"""Paired bootstrap of AP differences between two experiments over test frames (and seeds).

The paper reports no error bars. For a comparison "experiment A against baseline B" we resample the test
frames with replacement (the same frames for A and B: paired) and, with several seeds, the seeds of each
experiment with replacement; each resample's statistic is mean-over-seeds AP(A) - mean-over-seeds AP(B)
on the resampled frames, evaluated by the same KITTI/VoD evaluator as every table (its overlaps computed
once per run, `lerojd.evaluation.core.FrameSet.take`: the same numbers, about 40 % less CPU). The point
estimate is that difference on the original frames; the interval is the 2.5 / 97.5 percentiles of the
resamples.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from lerojd.data.vod import Labels
from lerojd.evaluation.core import FrameSet, prepare, score

PREPARE_KEYS = ("classes", "trig", "device")  # the keys of evaluate_kw that `prepare` takes; `score` the rest


def _ap_table(metrics: dict, regions: Sequence[str]) -> dict[tuple[str, str, str], float]:
    return {(r, c, k): float(v) for r in regions for c, kinds in metrics[r].items() for k, v in kinds.items()}


def _mean_ap(sets: Sequence[FrameSet], picks, seed_picks, regions, score_kw) -> dict[tuple[str, str, str], float]:
    """{(region, class, kind): mean over the picked seeds of AP on the picked frames}; a seed drawn
    twice is scored once (the same numbers)."""
    tables = {s: _ap_table(score(sets[s].take(picks), **score_kw), regions) for s in sorted(set(seed_picks))}
    picked = [tables[s] for s in seed_picks]
    return {key: float(np.mean([t[key] for t in picked])) for key in picked[0]}


def paired_bootstrap(gt: Mapping[str, Labels], runs_a: Sequence[Mapping[str, Labels]],
                     runs_b: Sequence[Mapping[str, Labels]], frames: Sequence[str], *, resamples: int = 200,
                     seed: int = 0, regions: Sequence[str] = ("entire", "sr", "mr"),
                     evaluate_kw: Mapping | None = None) -> dict[tuple[str, str, str], dict[str, float]]:
    """{(region, class, kind): {"diff", "ci_low", "ci_high"}} of AP(A) - AP(B) in percentage points.

    gt: frame -> ground-truth Labels; runs_a / runs_b: per seed, frame -> predicted Labels (a frame
    without predictions counts as no detections); frames: the test frames; evaluate_kw: passed to
    `lerojd.evaluation.folder.evaluate` (regions mapping, recall_points, iou); `regions` names those reported.
    """
    if not runs_a or not runs_b:
        raise ValueError("paired_bootstrap needs at least one run (seed) of each experiment")
    if resamples < 1:
        raise ValueError(f"resamples must be >= 1, got {resamples}")
    kw = dict(evaluate_kw or {})
    if isinstance(kw.get("regions"), Mapping):  # score only the reported regions (the matching dominates)
        kw["regions"] = {name: region for name, region in kw["regions"].items() if name in regions}
    prepare_kw = {key: kw.pop(key) for key in PREPARE_KEYS if key in kw}
    frames = list(frames)
    n = len(frames)
    # Overlaps once per run; each resample only gathers its frames' rows (FrameSet.take).
    sets_a = [prepare(gt, run, frames=frames, **prepare_kw) for run in runs_a]
    sets_b = [prepare(gt, run, frames=frames, **prepare_kw) for run in runs_b]
    everything = np.arange(n)
    point_a = _mean_ap(sets_a, everything, range(len(runs_a)), regions, kw)
    point_b = _mean_ap(sets_b, everything, range(len(runs_b)), regions, kw)
    rng = np.random.default_rng(seed)
    draws = {key: np.empty(resamples) for key in point_a}
    for i in range(resamples):
        picks = rng.integers(0, n, size=n)
        seeds_a = rng.integers(0, len(runs_a), size=len(runs_a))
        seeds_b = rng.integers(0, len(runs_b), size=len(runs_b))
        a = _mean_ap(sets_a, picks, seeds_a, regions, kw)
        b = _mean_ap(sets_b, picks, seeds_b, regions, kw)
        for key in draws:
            draws[key][i] = a[key] - b[key]
    return {key: {"diff": point_a[key] - point_b[key], "ci_low": float(np.percentile(draws[key], 2.5)),
                  "ci_high": float(np.percentile(draws[key], 97.5))} for key in draws}
