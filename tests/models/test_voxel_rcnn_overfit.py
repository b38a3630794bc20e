"""Voxel R-CNN overfits a few frames: AP >= 90 through `lerojd.evaluation.folder`, both stages trained.

The frames are the learnable VoD's train and val frames (tests/support/learnable.py: written from the camera frame,
independently of lerojd.data.boxes; 8 frames, 56 objects a class). Eight frames because the R11 AP of a class
with n < 40 ground-truth boxes cannot exceed about n / 4 of its 11 recall points (the devkit's 41 score
thresholds, every fourth used), so the 28 boxes a class of four frames would cap it near 64. Detections go
through the evaluator as `lerojd predict` writes them (camera-frame labels). The model is the `small`
scale over the lattice's range with 0.1 m voxels, which fits within the test's 50 steps (the 0.2 m of
`small` needs about twice as many for the pedestrians).
"""

from __future__ import annotations

import pytest
import torch

from lerojd.data.dataset import DetectionDataset, FrameAssembler, load_index_set
from lerojd.data.vod import VodLayout
from lerojd.evaluation.folder import evaluate
from lerojd.models import build_detector, collate, load_model_config, model_config_from_dict
from lerojd.runtime.threads import one_torch_thread
from lerojd.training.inference import ground_truth, predict_labels
from tests.support.fitting import fit_batches
from tests.support.learnable import MODEL, REPO, write_learnable_vod

STEPS = 50


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    with one_torch_thread():
        vod = write_learnable_vod(tmp_path_factory.mktemp("vrcnn_overfit") / "vod")
        cfg = load_model_config(REPO / "config/models/voxel_rcnn.yaml", "small")
        cfg = model_config_from_dict({**cfg.to_dict(), "point_cloud_range": MODEL["point_cloud_range"],
                                      "bn_momentum": MODEL["bn_momentum"], "voxel_size": [0.1, 0.1, 0.2]})
        assembler = FrameAssembler(VodLayout(vod["root"]), "RL", base=load_index_set(vod["base"]))
        dataset = DetectionDataset(assembler, vod["frames"]["train"] + vod["frames"]["val"],
                                   point_range=cfg.point_cloud_range)
        batches = [collate([dataset[i] for i in range(k, k + 4)]) for k in (0, 4)]
        torch.manual_seed(0)
        model = build_detector(cfg)
        _, parts = fit_batches(model, batches, STEPS)
        predicted = predict_labels(model, dataset, torch.device("cpu"), batch_size=4)
        yield {"parts": parts, "metrics": evaluate(ground_truth(dataset), predicted)}


def test_both_stages_learn(fitted):
    parts = fitted["parts"]
    assert parts["cls"] < 0.1 and parts["loc"] < 0.1, parts  # the RPN
    assert parts["rcnn_reg"] < 0.1 and parts["rcnn_corner"] < 0.1, parts  # the refinement head


def test_ap_at_least_90_on_the_fitted_frames(fitted):
    entire = fitted["metrics"]["entire"]
    assert entire["mAP"]["3d"] >= 90.0, entire
    assert all(entire[c]["3d"] >= 80.0 for c in ("Car", "Pedestrian", "Cyclist")), entire
