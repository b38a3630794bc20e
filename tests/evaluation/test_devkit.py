"""Exactness: our AP equals the VoD devkit's (`vod.evaluation`) on random scenes, within 0.01 points.

The devkit is the oracle for the entire area (custom_method 0) and the driving corridor (3). It has
no range bins, so for SR / MR its own corridor test does the filtering: `clean_data` is handed each
box's location with the camera depth z mapped affinely onto the corridor's lateral axis, x' =
-4 + 8 (z - lo) / (hi - lo - 0.5e-4), z' = 0, so that its `x' < -4 or x' > 4` test ignores exactly the
boxes outside [lo, hi) (label files hold 4 decimals, so the half step turns its closed interval into
the half-open bin). The bins are stated here (BINS), not taken from lerojd; the location is used
nowhere else in `clean_data`, and overlaps come from the real locations.
`do_eval` is called directly with three IoU sets (KITTI strict, VoD, a custom one) and both the
R11 and R40 numbers are compared.
"""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from lerojd.data.predictions import frame_files, read_prediction_dir
from lerojd.data.vod import read_labels
from lerojd.evaluation.folder import evaluate
from tests.support.evaluation_scenes import write_scene

DEVKIT_MISSING = "the VoD devkit (vod-tudelft, in the test extra) is not installed"
keo = pytest.importorskip("vod.evaluation.kitti_official_evaluate", reason=DEVKIT_MISSING)
common = pytest.importorskip("vod.evaluation.evaluation_common", reason=DEVKIT_MISSING)

CLASSES = ("Car", "Pedestrian", "Cyclist")
TOLERANCE = 0.01  # percentage points
# [overlap set, metric (bbox, bev, 3d), class (Car, Pedestrian, Cyclist)]
KITTI_SET = np.array([[0.7, 0.5, 0.5]] * 3)
VOD_SET = np.array([[0.7, 0.5, 0.5], [0.5, 0.25, 0.25], [0.5, 0.25, 0.25]])
CUSTOM = {"Car": {"bev": 0.6, "3d": 0.45}, "Pedestrian": {"bev": 0.3, "3d": 0.2}, "Cyclist": {"bev": 0.4, "3d": 0.35}}
CUSTOM_SET = np.array([[0.7, 0.5, 0.5], [0.6, 0.3, 0.4], [0.45, 0.2, 0.35]])
IOU_SETS = {"kitti": (0, "kitti"), "vod": (1, "vod"), "custom": (2, CUSTOM)}

worst = {"diff": 0.0}  # the largest difference seen, reported at the end of the session


def devkit_ap(gt_annos, dt_annos, method: int) -> dict:
    """{(iou set index, recall points, metric): (3,) AP per class} from the devkit's do_eval."""
    min_overlaps = np.stack([KITTI_SET, VOD_SET, CUSTOM_SET])
    with contextlib.redirect_stdout(io.StringIO()):
        _, bev, d3, _, _, bev40, d340, _ = keo.do_eval(gt_annos, dt_annos, [0, 1, 2], min_overlaps,
                                                       compute_aos=True, custom_method=method)
    out = {}
    for k in range(3):
        out[(k, 11, "bev")], out[(k, 11, "3d")] = bev[:, 0, k], d3[:, 0, k]
        out[(k, 40, "bev")], out[(k, 40, "3d")] = bev40[:, 0, k], d340[:, 0, k]
    return out


BINS = {"sr": (0.0, 30.0), "mr": (30.0, 50.0)}  # camera depth z in m, [lo, hi): the paper's range bins
FILE_STEP = 1e-4  # the label files' resolution of a location (4 decimals)
DEVKIT_CLEAN_DATA = keo.clean_data  # the unpatched function (each bin wraps this one, not the last wrapper)


def bin_clean_data(lo: float, hi: float):
    """The devkit's clean_data, its corridor test fed depths mapped onto its lateral axis (docstring)."""

    def fake(location):
        z = np.asarray(location, dtype=np.float64).reshape(-1, 3)[:, 2]
        lateral = -4.0 + 8.0 * (z - lo) / (hi - lo - FILE_STEP / 2)
        return np.column_stack([lateral, np.zeros_like(z), np.zeros_like(z)])

    def clean_data(gt_anno, dt_anno, current_class, difficulty, roi_clean=False):
        gt_anno = {**gt_anno, "location": fake(gt_anno["location"])}
        dt_anno = {**dt_anno, "location": fake(dt_anno["location"])}
        return DEVKIT_CLEAN_DATA(gt_anno, dt_anno, current_class, difficulty, roi_clean=True)

    return clean_data


def compare(ours: dict, ref: dict, region: str) -> float:
    largest = 0.0
    for (k, points, metric), values in ref.items():
        mine = ours[(k, points)][region]
        for c, cls in enumerate(CLASSES):
            diff = abs(mine[cls][metric] - values[c])
            largest = max(largest, diff)
            assert diff <= TOLERANCE, (region, cls, metric, points, k, mine[cls][metric], values[c])
    return largest


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_matches_devkit_on_random_scenes(seed, tmp_path, monkeypatch):
    frames = 30 if seed else 12
    gt_dir, dt_dir = write_scene(tmp_path, seed, frames)
    ids = sorted(frame_files(dt_dir))
    gt_annos = common.get_label_annotations(str(gt_dir), ids)
    dt_annos = common.get_label_annotations(str(dt_dir), ids)
    gt = {f: read_labels(gt_dir / f"{f}.txt") for f in ids}
    preds = read_prediction_dir(dt_dir)
    ours = {(k, points): evaluate(gt, preds, iou=spec, recall_points=points)
            for k, spec in IOU_SETS.values() for points in (11, 40)}
    largest = compare(ours, devkit_ap(gt_annos, dt_annos, 0), "entire")
    largest = max(largest, compare(ours, devkit_ap(gt_annos, dt_annos, 3), "corridor"))
    for name, (lo, hi) in BINS.items():
        monkeypatch.setattr(keo, "clean_data", bin_clean_data(lo, hi))
        largest = max(largest, compare(ours, devkit_ap(gt_annos, dt_annos, 3), name))
    monkeypatch.undo()
    worst["diff"] = max(worst["diff"], largest)
    print(f"seed {seed}: largest AP difference to the devkit {largest:.2e} points")
    # the scenes exercise what they should: some AP strictly between 0 and 100
    vod = ours[(1, 11)]
    assert any(0 < vod[r][c]["3d"] < 100 for r in vod for c in CLASSES)


def test_devkit_result_keys_match_ours(tmp_path):
    """get_official_eval_result (the devkit's public entry) agrees with do_eval's VoD numbers we compare."""
    gt_dir, dt_dir = write_scene(tmp_path, 7, 15)
    ids = sorted(frame_files(dt_dir))
    gt_annos = common.get_label_annotations(str(gt_dir), ids)
    dt_annos = common.get_label_annotations(str(dt_dir), ids)
    with contextlib.redirect_stdout(io.StringIO()):
        entire = keo.get_official_eval_result(gt_annos, dt_annos, [0, 1, 2], custom_method=0)["entire_area"]
        roi = keo.get_official_eval_result(gt_annos, dt_annos, [0, 1, 2], custom_method=3)["roi"]
    ours = evaluate({f: read_labels(gt_dir / f"{f}.txt") for f in ids}, read_prediction_dir(dt_dir))
    for cls in CLASSES:
        for metric in ("3d", "bev"):
            assert ours["entire"][cls][metric] == pytest.approx(entire[f"{cls}_{metric}_all"], abs=TOLERANCE)
            assert ours["corridor"][cls][metric] == pytest.approx(roi[f"{cls}_{metric}_all"], abs=TOLERANCE)
