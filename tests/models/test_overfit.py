"""Overfitting: four frames read from disk, enough steps, then every box recovered with its heading.

Shows that the label conversion, targets, losses, decoding, NMS and the conversion back agree (issue 4's
quality bar). The frames are the train frames of the learnable VoD (tests/support/learnable.py: written from
the camera frame, independently of lerojd.data.boxes, with a radar yawed against the camera). The detector
reads them as training does (`FrameAssembler`: label files -> radar-frame boxes), and its detections are
turned into camera-frame labels as `lerojd predict` writes them; these are compared with the label files
on disk, not with anything that went through the same conversion. So a flipped direction bin, a flipped
sign of ry or an ignored sensor yaw shows up as a heading error. Training learns around anchors at a
wrong height, so the anchors themselves are checked against the labelled objects' height too.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lerojd.data.dataset import DetectionDataset, FrameAssembler, load_index_set
from lerojd.data.predictions import detections_to_labels
from lerojd.data.vod import VodLayout, read_labels
from lerojd.models import ModelConfig, build_detector, collate, load_model_config
from lerojd.runtime.threads import one_torch_thread
from lerojd.training.inference import predict_labels
from tests.support.fitting import fit_batches
from tests.support.learnable import write_configs, write_learnable_vod

STEPS = 60
HEADING_TOLERANCE = 0.08  # rad: well below the radar's yaw (0.15) and a half-turn
HEIGHT_TOLERANCE = 0.06  # m: bottom height (camera y) of a detection against its label


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def match_by_centre(gt, det) -> np.ndarray:
    """Index of the nearest same-class detection (camera x, z of the bottom centre) per label row, -1 if
    none lies within 0.5 m."""
    out = np.full(len(gt), -1)
    for i in range(len(gt)):
        same = np.nonzero(det.name == gt.name[i])[0]
        if len(same):
            d = np.hypot(*(det.loc[same][:, [0, 2]] - gt.loc[i, [0, 2]]).T)
            if d.min() < 0.5:
                out[i] = same[np.argmin(d)]
    return out


@pytest.fixture(scope="module", params=["fp32", "bf16"])
def fitted(request, tmp_path_factory):
    """The fit in each precision (lerojd.runtime.precision): both must learn every box with its heading."""
    # one intra-op thread: on a small, shared CPU two threads are many times slower for these sizes
    with one_torch_thread():
        yield fit(tmp_path_factory, request.param)


def fit(tmp_path_factory, precision: str) -> dict:
    root = tmp_path_factory.mktemp("overfit")
    vod = write_learnable_vod(root / "vod")
    model_yaml, _ = write_configs(root)
    cfg = load_model_config(model_yaml, "learnable")
    cfg = ModelConfig.from_dict({**cfg.to_dict(), "max_pillars_train": 6000, "max_pillars_eval": 6000})
    assembler = FrameAssembler(VodLayout(vod["root"]), "RL", base=load_index_set(vod["base"]))
    dataset = DetectionDataset(assembler, vod["frames"]["train"], point_range=cfg.point_cloud_range)
    torch.manual_seed(0)
    model = build_detector(cfg)
    model.precision = precision
    batch = collate([dataset[i] for i in range(len(dataset))])
    _, parts = fit_batches(model, [batch], STEPS)
    predicted = predict_labels(model, dataset, torch.device("cpu"), batch_size=4)
    labels = {f: read_labels(assembler.layout.label(f)) for f in dataset.frames}
    return {"parts": parts, "predicted": predicted, "labels": labels, "model": model,
            "calib": assembler.layout.calib(dataset.frames[0])}


def test_losses_fall(fitted):
    assert fitted["parts"]["cls"] < 0.1 and fitted["parts"]["loc"] < 0.1, fitted["parts"]


def test_every_labelled_box_is_found_with_its_heading_and_height(fitted):
    errors = {"heading": [], "height": [], "found": 0, "total": 0}
    for frame, gt in fitted["labels"].items():
        det = fitted["predicted"][frame]
        assert len(det) <= len(gt) + 3, (frame, len(det))  # a few spare detections at most
        idx = match_by_centre(gt, det)
        errors["found"] += int((idx >= 0).sum())
        errors["total"] += len(gt)
        hit = idx >= 0
        errors["heading"].append(np.abs(wrap(det.ry[idx[hit]] - gt.ry[hit])))
        errors["height"].append(np.abs(det.loc[idx[hit], 1] - gt.loc[hit, 1]))
        # sizes: dims (h, w, l) within 10 %
        np.testing.assert_allclose(det.dims_hwl[idx[hit]], gt.dims_hwl[hit], rtol=0.1)
    assert errors["found"] == errors["total"], errors
    heading, height = np.concatenate(errors["heading"]), np.concatenate(errors["height"])
    assert np.median(heading) < HEADING_TOLERANCE / 2 and np.quantile(heading, 0.9) < HEADING_TOLERANCE, \
        np.sort(heading)[-10:]
    assert np.median(height) < HEIGHT_TOLERANCE / 2 and np.quantile(height, 0.9) < HEIGHT_TOLERANCE, \
        np.sort(height)[-10:]


def test_the_anchors_stand_where_the_labelled_objects_stand(fitted):
    """Every anchor, turned into a camera-frame label as a detection would be, has its bottom at the
    height of the labelled objects' bottoms (the config's anchor bottoms are the road of these frames).

    Regression starts from the anchors, so training alone would learn around a wrong anchor height; this
    checks the anchors themselves against the label files.
    """
    model = fitted["model"]
    anchors, classes = model.anchors.numpy(), model.anchor_classes.numpy()
    every = np.arange(0, len(anchors), 97)  # a spread sample of grid positions, classes and rotations
    as_labels = detections_to_labels(anchors[every], np.ones(len(every)), classes[every], fitted["calib"])
    gt = [labels for labels in fitted["labels"].values()]
    for name in ("Car", "Pedestrian", "Cyclist"):
        ground = np.concatenate([g.loc[g.name == name, 1] for g in gt])
        mine = as_labels.loc[as_labels.name == name, 1]
        assert len(mine) and np.abs(mine - np.median(ground)).max() < 0.02, (name, np.median(ground), mine[:5])
