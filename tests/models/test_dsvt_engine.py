"""DSVT-P through the real engine: `lerojd train --model-config config/models/dsvt_p.yaml`-style YAML at
scale `small` (over the learnable fixture's range) trains, writes weights.pt and metrics.json, the
checkpoint's model config rebuilds the detector, and `lerojd predict` on those weights writes detections."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from lerojd.cli import main as cli_main
from lerojd.data.predictions import read_prediction_dir
from lerojd.data.vod import read_frame_ids
from lerojd.models import build_detector, load_model_config, model_config_from_dict
from lerojd.models.dsvt import DSVTConfig
from lerojd.runtime.threads import one_torch_thread
from lerojd.training import checkpoint
from tests.support.learnable import MODEL, TRAIN, write_learnable_vod

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    with one_torch_thread():
        root = tmp_path_factory.mktemp("dsvt_engine")
        vod = write_learnable_vod(root / "vod")
        doc = yaml.safe_load((REPO / "config/models/dsvt_p.yaml").read_text())
        doc["scales"]["small"].update(point_cloud_range=MODEL["point_cloud_range"], bn_momentum=0.1)
        model_yaml, train_yaml = root / "dsvt.yaml", root / "train.yaml"
        model_yaml.write_text(yaml.safe_dump(doc))
        train_yaml.write_text(yaml.safe_dump({**TRAIN, "max_epochs_first": 2, "min_epochs": 1, "patience": 1}))
        out = root / "run"
        args = ["train", "--data-root", str(vod["root"]), "--split-dir", str(vod["split_dir"]), "--base",
                str(vod["base"]), "--modality", "RL", "--model-config", str(model_yaml), "--scale", "small",
                "--train-config", str(train_yaml), "--seed", "0", "--weights-out", str(out / "weights.pt"),
                "--metrics-out", str(out / "metrics.json"), "--log", str(out / "train.log"), "--checkpoint-dir",
                str(out / "ckpt"), "--no-progress"]
        assert cli_main(args) == 0
        yield {"vod": vod, "out": out, "model_yaml": model_yaml}


def test_train_writes_weights_and_metrics_of_the_dsvt_model(run):
    out = run["out"]
    metrics = json.loads((out / "metrics.json").read_text())
    ckpt = checkpoint.load(out / "weights.pt")
    cfg = model_config_from_dict(ckpt["model_config"])
    assert isinstance(cfg, DSVTConfig) and cfg == load_model_config(run["model_yaml"], "small")
    model = build_detector(cfg)
    model.load_state_dict(ckpt["model"])  # every parameter and buffer of the saved detector
    assert ckpt["model_config"]["detector"] == "dsvt_p" and metrics["config"]["model"] == cfg.to_dict()
    assert metrics["epochs_run"] >= 1 and len(metrics["train_loss"]) == metrics["epochs_run"]
    assert set(metrics["test"]["entire"]["mAP"]) == {"3d", "bev"}


def test_predict_on_the_trained_weights_writes_every_test_frame(run, tmp_path):
    vod = run["vod"]
    assert cli_main(["predict", "--weights", str(run["out"] / "weights.pt"), "--data-root", str(vod["root"]),
                     "--split-dir", str(vod["split_dir"]), "--split", "test", "--base", str(vod["base"]),
                     "--out-dir", str(tmp_path / "pred")]) == 0
    predictions = read_prediction_dir(tmp_path / "pred")
    assert sorted(predictions) == sorted(read_frame_ids(vod["split_dir"] / "test.txt"))
