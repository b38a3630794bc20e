"""DSVT-P overfits a few frames: AP >= 90 through `lerojd.evaluation.folder`.

Six frames of the learnable VoD (tests/support/learnable.py: the four train scenes and the two unseen test scenes,
so 42 objects of each class; with fewer than 37 objects a class the devkit's 41-point threshold sampling
caps R11 AP below 90 even for perfect detections), read as training reads them (RL, radar frame), fitted
with the `small` scale over the fixture's range. Detections go through `predict_labels` into camera-frame
labels and are scored against the label files on disk.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from lerojd.data.dataset import DetectionDataset, FrameAssembler, load_index_set
from lerojd.data.vod import VodLayout, read_labels
from lerojd.evaluation.folder import evaluate
from lerojd.models import build_detector, collate, load_model_config, model_config_from_dict
from lerojd.runtime.threads import one_torch_thread
from lerojd.training.inference import predict_labels
from tests.support.fitting import fit_batches
from tests.support.learnable import MODEL, write_learnable_vod

REPO = Path(__file__).resolve().parents[2]
STEPS = 100


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    with one_torch_thread():
        vod = write_learnable_vod(tmp_path_factory.mktemp("dsvt_overfit") / "vod")
        cfg = load_model_config(REPO / "config/models/dsvt_p.yaml", "small")
        cfg = model_config_from_dict({**cfg.to_dict(), "point_cloud_range": MODEL["point_cloud_range"],
                                      "bn_momentum": 0.1})  # statistics that catch up within the fit
        frames = vod["frames"]["train"] + vod["frames"]["test"][2:]
        assembler = FrameAssembler(VodLayout(vod["root"]), "RL", base=load_index_set(vod["base"]))
        dataset = DetectionDataset(assembler, frames, point_range=cfg.point_cloud_range)
        torch.manual_seed(0)
        model = build_detector(cfg)
        batch = collate([dataset[i] for i in range(len(dataset))])
        first, parts = fit_batches(model, [batch], STEPS)
        predicted = predict_labels(model, dataset, torch.device("cpu"), batch_size=len(frames))
        labels = {f: read_labels(assembler.layout.label(f)) for f in frames}
        yield {"first": first, "last": parts, "metrics": evaluate(labels, predicted)}


def test_losses_fall(fitted):
    for name in ("hm", "loc", "iou_reg"):
        assert fitted["last"][name] < 0.3 * fitted["first"][name], (name, fitted["first"], fitted["last"])


def test_ap_of_the_fitted_frames_is_at_least_90(fitted):
    entire = fitted["metrics"]["entire"]
    assert entire["mAP"]["3d"] >= 90.0, entire
    assert min(entire[c]["3d"] for c in ("Car", "Pedestrian", "Cyclist")) >= 80.0, entire
