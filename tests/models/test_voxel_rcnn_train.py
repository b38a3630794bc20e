"""Voxel R-CNN through the engine: `lerojd train --model-config config/models/voxel_rcnn.yaml` (the small
scale over the learnable VoD's range) writes weights.pt and metrics.json, the checkpoint names its detector
and round-trips through `model_config_from_dict`, and `lerojd predict` on those weights writes detections."""

from __future__ import annotations

import json

import pytest
import yaml

from lerojd.cli import main as cli_main
from lerojd.data.predictions import read_prediction_dir
from lerojd.models import model_config_from_dict
from lerojd.models.voxel_rcnn import VoxelRCNNConfig
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import checkpoint
from tests.support.learnable import MODEL, REPO, TRAIN, write_learnable_vod


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    with one_torch_thread():
        root = tmp_path_factory.mktemp("vrcnn_train")
        vod = write_learnable_vod(root / "vod")
        doc = yaml.safe_load((REPO / "config/models/voxel_rcnn.yaml").read_text())
        scale = {**doc["scales"]["small"], "point_cloud_range": MODEL["point_cloud_range"],
                 "bn_momentum": MODEL["bn_momentum"]}
        model_yaml, train_yaml = root / "model.yaml", root / "train.yaml"
        model_yaml.write_text(yaml.safe_dump({**doc, "scales": {"learnable": scale}}))
        train_yaml.write_text(yaml.safe_dump({**TRAIN, "batch_size": 4, "max_epochs_first": 2, "min_epochs": 1,
                                              "patience": 1}))
        out = root / "run"
        args = ["train", "--data-root", str(vod["root"]), "--split-dir", str(vod["split_dir"]), "--base",
                str(vod["base"]), "--modality", "RL", "--model-config", str(model_yaml), "--scale", "learnable",
                "--train-config", str(train_yaml), "--seed", "0", "--weights-out", str(out / "weights.pt"),
                "--metrics-out", str(out / "metrics.json"), "--log", str(out / "train.log"), "--checkpoint-dir",
                str(out / "ckpt"), "--no-progress", "--device", "cpu"]
        assert cli_main(args) == 0
        pred_dir = root / "pred"
        assert cli_main(["predict", "--weights", str(out / "weights.pt"), "--data-root", str(vod["root"]),
                         "--split-dir", str(vod["split_dir"]), "--split", "val", "--base", str(vod["base"]),
                         "--out-dir", str(pred_dir), "--device", "cpu"]) == 0
        yield {"out": out, "pred_dir": pred_dir, "vod": vod}


def test_train_writes_weights_and_metrics_of_a_voxel_rcnn(trained):
    out = trained["out"]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["epochs_run"] == 2 and len(metrics["train_loss"]) == 2
    assert metrics["config"]["model"]["detector"] == "voxel_rcnn"
    ckpt = checkpoint.load(out / "weights.pt")
    cfg = model_config_from_dict(ckpt["model_config"])
    assert isinstance(cfg, VoxelRCNNConfig) and cfg.to_dict() == ckpt["model_config"]
    assert any(k.startswith("roi_head.") for k in ckpt["model"]) and any(k.startswith("backbone3d.")
                                                                         for k in ckpt["model"])


def test_predict_on_the_weights_writes_every_frame(trained):
    predicted = read_prediction_dir(trained["pred_dir"])
    assert set(predicted) == set(trained["vod"]["frames"]["val"])
