"""Evaluator: hand-made cases with known AP, the ignore rules, regions and IoU-set configuration."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lerojd.data.vod import Labels
from lerojd.errors import ConfigError, DataError
from lerojd.evaluation.core import prepare, score
from lerojd.evaluation.folder import DEFAULT_REGIONS, KITTI_IOU, VOD_IOU, Region, evaluate, iou_set, regions_from_config
from lerojd.evaluation.matching import get_thresholds

# KITTI's sampling fills all 41 PR points only with more than 40 counted boxes of a class: fewer,
# and even a perfect detector scores below 100 (20 boxes: 5 / 11). Hand cases therefore repeat a frame.
FRAMES = 48
SIZE = {"Car": (1.6, 1.8, 4.2), "Pedestrian": (1.7, 0.6, 0.6), "Cyclist": (1.7, 0.7, 1.8)}
CLASSES = ("Car", "Pedestrian", "Cyclist")


def labels(rows: list[dict]) -> Labels:
    """Labels from dicts with name, x, z and optional ry, height (2D px), occluded, score, dims."""
    n = len(rows)
    if not n:
        return Labels()
    get = lambda key, default: np.array([r.get(key, default) for r in rows], dtype=float)  # noqa: E731
    names = np.array([r["name"] for r in rows], dtype=object)
    dims = np.array([r.get("dims", SIZE.get(r["name"], SIZE["Cyclist"])) for r in rows], dtype=float)
    top = np.full(n, 300.0)
    bbox = np.column_stack([np.full(n, 100.0), top, np.full(n, 200.0), top + get("height", 100.0)])
    return Labels(name=names, truncated=np.zeros(n), occluded=get("occluded", 0).astype(np.int64),
                  alpha=np.zeros(n), bbox=bbox, dims_hwl=dims,
                  loc=np.column_stack([get("x", 0.0), np.full(n, 1.5), get("z", 10.0)]), ry=get("ry", 0.3),
                  score=get("score", 1.0))


def repeat(rows: list[dict], frames: int = FRAMES) -> dict[str, Labels]:
    return {f"{f:05d}": labels(rows) for f in range(frames)}


def scene(frames: int = FRAMES) -> dict[str, Labels]:
    """Ground truth: every class in every region (corridor, sr and mr), a few boxes a frame."""
    gt = {}
    for f in range(frames):
        rows = []
        for c, cls in enumerate(CLASSES):
            rows.append({"name": cls, "x": -2.0 + c, "z": 8.0 + 2 * f % 15, "ry": 0.1 * f})   # corridor, sr
            rows.append({"name": cls, "x": 6.0 + 2 * c, "z": 35.0 + f % 10, "ry": -0.2 * f})  # mr
        gt[f"{f:05d}"] = labels(rows)
    return gt


def as_detections(gt: dict[str, Labels], score=lambda f, i: 0.9) -> dict[str, Labels]:
    out = {}
    for f, lab in gt.items():
        det = lab.select(np.ones(len(lab), dtype=bool))
        det.score = np.array([score(f, i) for i in range(len(lab))], dtype=float)
        out[f] = det
    return out


def ap(result, region="entire", cls="Car", metric="3d"):
    return result[region][cls][metric]


# ------------------------------------------------------------------------------------- known AP


def test_perfect_detector_scores_100_everywhere():
    gt = scene()
    result = evaluate(gt, as_detections(gt, score=lambda f, i: 0.5 + 0.01 * i))
    assert set(result) == {"entire", "corridor", "sr", "mr"}
    for region, per_class in result.items():
        assert set(per_class) == {*CLASSES, "mAP"}
        for cls in (*CLASSES, "mAP"):
            assert per_class[cls] == {"3d": pytest.approx(100.0), "bev": pytest.approx(100.0)}, (region, cls)


def test_no_detections_score_0():
    gt = scene()
    for frames_without in (dict.fromkeys(gt, Labels()), {}):
        result = evaluate(gt, frames_without, frames=list(gt))
        assert all(v == {"3d": 0.0, "bev": 0.0} for per_class in result.values() for v in per_class.values())


def test_one_confident_true_positive_of_many_gives_the_r11_floor():
    gt = {f"{f:05d}": labels([{"name": "Car", "x": 0.0, "z": 5.0 + f}]) for f in range(20)}
    preds = {"00000": labels([{"name": "Car", "x": 0.0, "z": 5.0, "score": 0.99}])}
    result = evaluate(gt, preds, frames=list(gt))
    assert ap(result) == pytest.approx(100 / 11) and ap(result, metric="bev") == pytest.approx(100 / 11)
    assert ap(result, "entire", "Pedestrian") == 0.0
    assert ap(evaluate(gt, preds, frames=list(gt), recall_points=40)) == 0.0  # recall 0 is not an R40 point


def test_few_boxes_fill_few_points():
    """One box a class: one threshold, so only the first PR point is filled (the devkit does the same)."""
    gt = scene(10)
    result = evaluate(gt, as_detections(gt))
    assert ap(result) == pytest.approx(100 * 5 / 11)  # 20 cars: points 0..19 filled -> 0, 4, 8, 12, 16
    assert ap(evaluate({"00000": gt["00000"]}, {"00000": as_detections(gt)["00000"]})) == pytest.approx(100 / 11)


def test_ranking_half_right_gives_known_ap():
    """Two frames: a TP at 0.9, an FP at 0.8, a TP at 0.7 -> precision 1, 2/3 over the recall range."""
    gt = {"00000": labels([{"name": "Car", "x": 0.0, "z": 10.0}]),
          "00001": labels([{"name": "Car", "x": 0.0, "z": 12.0}])}
    preds = {
        "00000": labels([{"name": "Car", "x": 0.0, "z": 10.0, "score": 0.9},
                         {"name": "Car", "x": 3.0, "z": 20.0, "score": 0.8}]),
        "00001": labels([{"name": "Car", "x": 0.0, "z": 12.0, "score": 0.7}]),
    }
    # thresholds [0.9, 0.7]: precision [1, 2/3] -> R11 (1 + 2/3 * 0 ...) only index 0 is filled (41 points)
    assert list(get_thresholds(np.array([0.9, 0.7]), 2)) == [0.9, 0.7]
    assert ap(evaluate(gt, preds)) == pytest.approx(100 / 11)
    assert ap(evaluate(gt, preds, recall_points=40)) == pytest.approx((2 / 3) / 40 * 100)


# ------------------------------------------------------------------------------------- ignore rules


def test_low_and_occluded_ground_truth_and_low_detections_are_ignored():
    gt = scene(4)
    base = evaluate(gt, as_detections(gt))
    extra_gt = {f: labels([{"name": "Car", "x": 1.0, "z": 20.0, "height": 40.0}]) for f in gt}  # height <= 40
    merged = {f: _cat(gt[f], extra_gt[f]) for f in gt}
    # the low box is ignored whether or not it is detected
    assert evaluate(merged, as_detections(gt)) == base
    assert evaluate(merged, as_detections(merged)) == base
    # a detection lower than 40 px is ignored even where nothing is; one of exactly 40 px counts (FP)
    low_fp = {f: _cat(d, labels([{"name": "Car", "x": -6.0, "z": 12.0, "height": 39.0, "score": 0.95}]))
              for f, d in as_detections(gt).items()}
    assert evaluate(gt, low_fp) == base
    fp40 = {f: _cat(d, labels([{"name": "Car", "x": -6.0, "z": 12.0, "height": 40.0, "score": 0.95}]))
            for f, d in as_detections(gt).items()}
    assert ap(evaluate(gt, fp40)) < 100.0
    # occlusion above max_occlusion (4 by default: all VoD levels count) makes a box ignored
    occluded = {f: labels([{"name": "Car", "x": 1.0, "z": 20.0, "occluded": 5}]) for f in gt}
    assert evaluate({f: _cat(gt[f], occluded[f]) for f in gt}, as_detections(gt)) == base
    two = {f: labels([{"name": "Car", "x": 1.0, "z": 20.0, "occluded": 2}]) for f in gt}
    assert ap(evaluate({f: _cat(gt[f], two[f]) for f in gt}, as_detections(gt))) < 100.0


def test_unknown_and_other_vod_classes_are_ignored_like_the_devkit():
    gt = scene(4)
    base = evaluate(gt, as_detections(gt))
    other = {f: labels([{"name": "Tram", "x": -5.0, "z": 15.0}, {"name": "bicycle", "x": 5.0, "z": 9.0},
                        {"name": "truck", "x": 9.0, "z": 40.0}]) for f in gt}
    with_other = {f: _cat(gt[f], other[f]) for f in gt}
    assert evaluate(with_other, as_detections(with_other)) == base
    # class names compare case-insensitively, as the devkit's lower()
    lower = {f: Labels(**{**lab.__dict__, "name": np.array([n.lower() for n in lab.name], dtype=object)})
             for f, lab in gt.items()}
    assert evaluate(lower, as_detections(gt)) == base


def test_class_confusion_is_a_miss_and_a_false_positive():
    gt = repeat([{"name": "Car", "x": 0.0, "z": 10.0}, {"name": "Pedestrian", "x": 2.0, "z": 10.0}])
    preds = repeat([{"name": "Pedestrian", "x": 0.0, "z": 10.0, "dims": SIZE["Car"], "score": 0.9},
                    {"name": "Pedestrian", "x": 2.0, "z": 10.0, "score": 0.8}])
    result = evaluate(gt, preds)
    assert ap(result, cls="Car") == 0.0
    assert ap(result, cls="Pedestrian") == pytest.approx(50.0)  # one FP per TP at every threshold


def test_duplicates_count_as_false_positives_above_the_lowest_threshold():
    gt = repeat([{"name": "Car", "x": 0.0, "z": 10.0}])
    exact = {"name": "Car", "x": 0.0, "z": 10.0}
    # half the frames: the box at 0.9 and a duplicate at 0.8; the other half: the box alone at 0.7
    preds = {f: labels([{**exact, "score": 0.9}, {**exact, "x": 0.1, "score": 0.8}] if i % 2 else
                       [{**exact, "score": 0.7}]) for i, f in enumerate(gt)}
    result = ap(evaluate(gt, preds))
    assert 60.0 < result < 100.0
    # a duplicate scoring below every true positive lies below the lowest threshold: no effect
    low = {f: labels([{**exact, "score": 0.9}, {**exact, "x": 0.1, "score": 0.5}]) for f in gt}
    assert ap(evaluate(gt, low)) == 100.0


def test_regions_ignore_boxes_and_detections_outside():
    # sr is [0, 30): a box at z = 30 is in mr; the corridor is closed: |x| <= 4 and z <= 25
    gt = repeat([{"name": "Car", "x": 0.0, "z": 30.0}, {"name": "Car", "x": 4.0, "z": 25.0}])
    found = evaluate(gt, repeat([{"name": "Car", "x": 4.0, "z": 25.0, "score": 0.9}]))
    assert ap(found, "sr") == 100.0 and ap(found, "corridor") == 100.0 and ap(found, "mr") == 0.0
    # a detection outside the bin is ignored there (not a false positive)
    far_fp = repeat([{"name": "Car", "x": 4.0, "z": 25.0, "score": 0.5},
                     {"name": "Car", "x": -3.0, "z": 45.0, "score": 0.9}])
    assert ap(evaluate(gt, far_fp), "sr") == 100.0
    assert ap(evaluate(gt, far_fp), "entire") < ap(found, "entire")


# The range bins, stated here independently of lerojd.evaluation.protocol: camera-frame depth z of the
# box's bottom centre, short range 0 <= z < 30 m, mid range 30 <= z < 50 m (half-open, as in the release).
BIN_DEPTHS = (-0.5, -0.01, 0.0, 0.01, 29.99, 30.0, 30.01, 49.99, 50.0, 50.01)
IN_SR = {z: 0.0 <= z < 30.0 for z in BIN_DEPTHS}
IN_MR = {z: 30.0 <= z < 50.0 for z in BIN_DEPTHS}


@pytest.mark.parametrize("depth", BIN_DEPTHS)
def test_range_bins_hold_the_boxes_on_their_side_of_0_30_and_50_m(depth):
    """One car at `depth` in every frame (and one at 15 m, always in SR, so that SR always has a box).

    Found, it scores 100 in a bin that holds it; missed (detections only of the 15 m car), the bin that
    holds it loses recall; a bin that does not hold it ignores it either way.
    """
    side = {"name": "Car", "x": 3.0, "z": 15.0}
    probe = {"name": "Car", "x": -3.0, "z": depth}
    gt = repeat([side, probe])
    found = evaluate(gt, repeat([{**side, "score": 0.9}, {**probe, "score": 0.8}]))
    missed = evaluate(gt, repeat([{**side, "score": 0.9}]))
    assert ap(found, "sr") == 100.0 and ap(found, "entire") == 100.0
    assert (ap(missed, "sr") < 100.0) == IN_SR[depth] and ap(missed, "sr") > 0.0
    assert ap(found, "mr") == (100.0 if IN_MR[depth] else 0.0)  # no box in MR: AP 0
    assert ap(missed, "mr") == 0.0
    # a false positive at `depth` costs precision only in the bin that holds it
    fp = evaluate(repeat([side]), repeat([{**side, "score": 0.5}, {**probe, "score": 0.9}]))
    assert (ap(fp, "sr") < 100.0) == IN_SR[depth]


def test_iou_sets_change_the_threshold():
    gt = repeat([{"name": "Car", "x": 0.0, "z": 10.0}])
    # shifted 1.2 m along its 4.2 m length: BEV IoU about 3.0 / 5.4 = 0.56, between 0.5 and 0.7
    preds = repeat([{"name": "Car", "x": 1.2 * np.cos(0.3), "z": 10.0 - 1.2 * np.sin(0.3), "score": 0.9}])
    assert ap(evaluate(gt, preds, iou="vod"), metric="bev") == 100.0
    assert ap(evaluate(gt, preds, iou="kitti"), metric="bev") == 0.0
    assert ap(evaluate(gt, preds, iou=KITTI_IOU), metric="bev") == 0.0
    assert ap(evaluate(gt, preds, iou="Car=0.55,Pedestrian=0.5,Cyclist=0.5"), metric="bev") == 100.0
    assert ap(evaluate(gt, preds, iou="Car=0.6,Pedestrian=0.5,Cyclist=0.5"), metric="bev") == 0.0


# ------------------------------------------------------------------------------------- configuration


def test_default_regions_equal_the_config_structure():
    assert DEFAULT_REGIONS == regions_from_config({
        "entire": {}, "corridor": {"x": [-4.0, 4.0], "z": [None, 25.0], "closed": True},
        "sr": {"z": [0.0, 30.0]}, "mr": {"z": [30.0, 50.0]},
    })
    assert DEFAULT_REGIONS["corridor"] == Region(x=(-4.0, 4.0), z=(None, 25.0), closed=True)
    loc = np.array([[4.0, 0, 25.0], [4.01, 0, 3.0], [0, 0, 25.01], [-4.0, 0, -3.0]])
    assert DEFAULT_REGIONS["corridor"].contains(loc).tolist() == [True, False, False, True]
    assert DEFAULT_REGIONS["sr"].contains(np.array([[0, 0, 0.0], [0, 0, 30.0], [0, 0, -0.1]])).tolist() == [
        True, False, False]


@pytest.mark.parametrize("mapping, key", [
    ({"sr": {"z": [30.0, 0.0]}}, "regions.sr.z"),
    ({"sr": {"q": [0.0, 1.0]}}, "regions.sr.q"),
    ({"sr": {"z": [0.0]}}, "regions.sr.z"),
    ({"sr": {"z": ["a", 1.0]}}, "regions.sr.z"),
    ({"sr": {"z": [0.0, 1.0], "closed": "yes"}}, "regions.sr.closed"),
    ({"sr": [0.0, 30.0]}, "regions.sr"),
    ({}, "regions"),
])
def test_bad_regions_name_the_key(mapping, key):
    with pytest.raises(ConfigError, match=rf"^{key.replace('.', '[.]')}\b"):
        regions_from_config(mapping)


def test_iou_set_parsing():
    assert iou_set("vod") == VOD_IOU and iou_set("KITTI") == KITTI_IOU
    assert iou_set("Car=0.7,Pedestrian=0.5,Cyclist=0.5") == KITTI_IOU
    assert iou_set({"Car": 0.6, "Pedestrian": {"bev": 0.3, "3d": 0.2}, "Cyclist": 0.4})["Pedestrian"] == {
        "bev": 0.3, "3d": 0.2}
    for bad, key in [("Car=0.7", "iou.Pedestrian"), ("Car=x,Pedestrian=0.5,Cyclist=0.5", "iou.Car"),
                     ("Car=1.5,Pedestrian=0.5,Cyclist=0.5", "iou.Car"), ("Bus=0.5", "iou.Bus"), ("strict", "iou")]:
        with pytest.raises(ConfigError, match=rf"^{key.replace('.', '[.]')}\b"):
            iou_set(bad)


def test_bad_api_input():
    gt = scene(2)
    with pytest.raises(ConfigError, match="recall_points"):
        evaluate(gt, as_detections(gt), recall_points=20)
    with pytest.raises(DataError, match="frame 00099"):
        evaluate(gt, {"00099": Labels()})
    nan = as_detections(gt)
    nan["00001"].score[2] = np.nan
    with pytest.raises(DataError, match="frame 00001: detection 2"):
        evaluate(gt, nan)


def test_frames_default_to_the_predictions():
    gt = scene(6)
    preds = as_detections(gt)
    only_two = {f: preds[f] for f in list(preds)[:2]}
    two_gt = {f: gt[f] for f in only_two}
    assert evaluate(gt, only_two) == evaluate(two_gt, only_two)  # other ground-truth frames are not evaluated
    assert ap(evaluate(gt, only_two, frames=list(gt))) < 100.0  # ... unless listed: then they are misses


def noisy_detections(gt: dict[str, Labels], seed: int) -> dict[str, Labels]:
    """Some boxes dropped, the rest moved and scored at random; every 7th frame has no detections."""
    rng = np.random.default_rng(seed)
    out = {}
    for i, (frame, lab) in enumerate(gt.items()):
        det = lab.select(rng.random(len(lab)) < 0.8)
        det.loc = det.loc + rng.normal(0.0, 0.3, det.loc.shape)
        det.score = rng.random(len(det))
        out[frame] = det if i % 7 else Labels()
    return out


def test_a_taken_frame_set_scores_as_the_evaluator_on_those_frames():
    gt = scene(24)
    preds = noisy_detections(gt, seed=5)
    frames = list(gt)
    picks = np.random.default_rng(6).integers(0, len(frames), size=len(frames))
    picks[:3] = 4  # a frame drawn three times counts three times
    keys = [f"{frames[j]}#{i}" for i, j in enumerate(picks)]
    expected = evaluate({k: gt[frames[j]] for k, j in zip(keys, picks, strict=True)},
                        {k: preds[frames[j]] for k, j in zip(keys, picks, strict=True)}, frames=keys)
    frame_set = prepare(gt, preds, frames=frames)
    assert score(frame_set.take(picks)) == expected
    assert score(frame_set.take(np.arange(len(frames)))) == score(frame_set) == evaluate(gt, preds, frames=frames)
    assert ap(expected) != ap(evaluate(gt, preds, frames=frames))  # the resample is not the original set


def shifted_scene() -> tuple[dict[str, Labels], dict[str, Labels]]:
    gt = scene(6)
    preds = as_detections(gt, score=lambda f, i: 0.3 + 0.05 * i)
    for f in preds:
        preds[f].loc = preds[f].loc + 0.2
    return gt, preds


def test_float64_trig_gives_the_same_numbers():
    gt, preds = shifted_scene()
    assert evaluate(gt, preds, trig="float64") == evaluate(gt, preds)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device (the overlaps on the GPU)")
def test_cuda_gives_the_same_numbers():
    gt, preds = shifted_scene()
    assert evaluate(gt, preds, device="cuda") == evaluate(gt, preds)


def _cat(a: Labels, b: Labels) -> Labels:
    return Labels(**{k: np.concatenate([np.asarray(getattr(a, k)), np.asarray(getattr(b, k))]) for k in a.__dict__})


def test_bev_and_3d_ap_use_their_own_overlaps():
    # right footprint, wrong height: BEV IoU 1, 3D IoU 0 (camera y is down; the detection floats 3 m up)
    gt = repeat([{"name": "Car", "x": 0.0, "z": 10.0}])
    preds = {f: labels([{"name": "Car", "x": 0.0, "z": 10.0, "score": 0.9}]) for f in gt}
    for det in preds.values():
        det.loc[:, 1] -= 3.0
    result = evaluate(gt, preds)
    assert ap(result, metric="bev") == 100.0 and ap(result, metric="3d") == 0.0


def test_an_overlap_equal_to_the_threshold_does_not_match():
    # the devkit compares overlaps with a strict `>` (docs/evaluation.md, section 8)
    gt = repeat([{"name": "Car", "x": 0.0, "z": 10.0}])
    preds = {f: labels([{"name": "Car", "x": 0.9, "z": 10.0, "score": 0.9}]) for f in gt}
    frame_set = prepare(gt, preds)
    bev, d3 = float(frame_set.pairs.bev[0]), float(frame_set.pairs.d3[0])
    assert 0.25 < bev < 1.0 and 0.25 < d3 < 1.0
    at = {"Car": {"bev": bev, "3d": d3}, "Pedestrian": 0.25, "Cyclist": 0.25}
    below = {"Car": {"bev": np.nextafter(bev, 0.0), "3d": np.nextafter(d3, 0.0)}, "Pedestrian": 0.25, "Cyclist": 0.25}
    assert ap(score(frame_set, iou=at), metric="bev") == ap(score(frame_set, iou=at)) == 0.0
    assert ap(score(frame_set, iou=below), metric="bev") == ap(score(frame_set, iou=below)) == 100.0


def test_an_iou_threshold_of_one_is_refused():
    for bad in ("Car=1.0,Pedestrian=0.5,Cyclist=0.5", {"Car": 0.7, "Pedestrian": {"bev": 1.0, "3d": 0.5},
                                                        "Cyclist": 0.5}):
        with pytest.raises(ConfigError, match="in \\[0, 1\\)"):
            iou_set(bad)
