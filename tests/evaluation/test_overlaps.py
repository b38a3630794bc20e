"""The evaluator's pair overlaps beyond the first chunk and the first frame: many frames of every class, in
chunks of a few pairs (so that a chunk's offset into the pair list matters), each pair's BEV and 3D IoU equal
to the devkit's own overlap matrices (vod-tudelft's calculate_iou_partly, which also splits frames in parts)."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from lerojd.data.predictions import frame_files
from lerojd.data.vod import read_labels
from lerojd.evaluation.overlaps import flatten, pair_overlaps
from tests.support.evaluation_scenes import write_scene

keo = pytest.importorskip("vod.evaluation.kitti_official_evaluate", reason="the VoD devkit is not installed")
common = pytest.importorskip("vod.evaluation.evaluation_common", reason="the VoD devkit is not installed")
METRICS = {"bev": 1, "d3": 2}  # the devkit's metric codes


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    gt_dir, dt_dir = write_scene(tmp_path_factory.mktemp("overlaps"), seed=11, frames=12)
    ids = sorted(frame_files(dt_dir))
    gt = [read_labels(gt_dir / f"{i}.txt") for i in ids]
    dt = [read_labels(dt_dir / f"{i}.txt") for i in ids]
    return ids, gt_dir, dt_dir, flatten(gt, detections=False), flatten(dt, detections=True)


def dense(pairs, gt, dt, values) -> list[np.ndarray]:
    """Per frame the (n_gt, n_dt) matrix of one overlap, zero where no pair was computed."""
    out = []
    for f in range(len(gt.start) - 1):
        m = np.zeros((gt.start[f + 1] - gt.start[f], dt.start[f + 1] - dt.start[f]))
        sel = (pairs.gt >= gt.start[f]) & (pairs.gt < gt.start[f + 1])
        m[pairs.gt[sel] - gt.start[f], pairs.dt[sel] - dt.start[f]] = values[sel]
        out.append(m)
    return out


@pytest.mark.parametrize("chunk_pairs", [1, 7, 1 << 16])
def test_pair_overlaps_in_chunks_equal_the_devkits_per_frame(scene, chunk_pairs):
    ids, gt_dir, dt_dir, gt, dt = scene
    pairs = pair_overlaps(gt, dt, chunk_pairs=chunk_pairs)
    assert len(pairs.gt) > 3 * 7  # more than three chunks of seven
    gt_annos = common.get_label_annotations(str(gt_dir), ids)
    dt_annos = common.get_label_annotations(str(dt_dir), ids)
    for name, metric in METRICS.items():
        with contextlib.redirect_stdout(io.StringIO()):
            reference, *_ = keo.calculate_iou_partly(dt_annos, gt_annos, metric, num_parts=5)
        ours = dense(pairs, gt, dt, getattr(pairs, name))
        assert len(reference) == len(ours)
        for frame, (r, o) in enumerate(zip(reference, ours, strict=True)):
            np.testing.assert_allclose(o, r.T, atol=1e-6, err_msg=f"{name} of frame {ids[frame]}")
